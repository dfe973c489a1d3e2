#include "sim/world/rerun.h"

namespace crowd::sim {

namespace {

/// The scenario with `seed` as the runner's rebuild makes it (0 keeps the scenario's own).
std::shared_ptr<const Scenario> seeded(std::shared_ptr<const Scenario> sc, uint64_t seed) {
    if (seed == 0 || seed == sc->params.seed) return sc;
    auto copy = std::make_shared<Scenario>(*sc);
    copy->params.seed = seed;
    return copy;
}

} // namespace

RecordedRun truncatedRun(const RecordedRun& run, int64_t frame) {
    using Kind = Intervention::Kind;
    RecordedRun out = run;
    out.interventions.clear();
    size_t lastRebuild = 0; // one past it
    for (size_t i = 0; i < run.interventions.size(); ++i) {
        const Kind k = run.interventions[i].second.kind;
        if (k == Kind::Reset || k == Kind::Load || k == Kind::Schedule) lastRebuild = i + 1;
    }
    for (size_t i = 0; i < run.interventions.size(); ++i)
        if (i < lastRebuild || run.interventions[i].first <= frame) out.interventions.push_back(run.interventions[i]);
    out.endFrame = frame;
    return out;
}

bool rerun(const RecordedRun& run, const BrainMaker& makeBrain, const RerunSink& sink, std::string* error,
           std::unique_ptr<World>* continued) {
    using Kind = Intervention::Kind;
    std::shared_ptr<const Scenario> scenario = run.scenario; // as edits leave it (a reset restarts from it)
    WorldOptions options = run.options;
    std::string brain = run.brain, record = run.brainRecord;
    uint64_t seed = run.scenario->params.seed;
    std::unique_ptr<World> world;
    auto build = [&](std::shared_ptr<const Scenario> sc, uint64_t s) {
        std::shared_ptr<const Scenario> withSeed = seeded(sc, s);
        std::string why;
        std::unique_ptr<World> w = World::create(withSeed, &why, options);
        if (!w) {
            *error = "frame " + std::to_string(world ? world->state().frame : 0) + ": " + why;
            return false;
        }
        w->setBrain(makeBrain(brain, record, *withSeed, withSeed->params.seed));
        world = std::move(w);
        scenario = sc;
        seed = withSeed->params.seed;
        if (sink.worldBuilt) sink.worldBuilt(*world);
        return true;
    };
    if (continued && *continued) {
        world = std::move(*continued);
        seed = world->scenario().params.seed;
        if (sink.worldBuilt) sink.worldBuilt(*world);
    } else if (!build(scenario, seed)) {
        return false;
    }
    size_t next = 0;
    const size_t count = run.interventions.size();
    for (;;) {
        // Everything recorded at this frame, in order, before it is simulated.
        while (next < count && run.interventions[next].first == world->state().frame) {
            const Intervention& i = run.interventions[next++].second;
            const int64_t frame = world->state().frame;
            const std::shared_ptr<const Scenario> current = scenario;
            if (isWorldIntervention(i.kind)) {
                std::string why;
                if (!applyIntervention(*world, i, &why)) {
                    *error = "frame " + std::to_string(frame) + ": " + interventionKindName(i.kind) + ": " + why;
                    return false;
                }
                if (i.kind == Kind::Edit) scenario = i.scenario;
                if (sink.intervened) sink.intervened(frame, i, i.kind == Kind::Edit ? *i.scenario : *current);
                continue;
            }
            if (sink.intervened) sink.intervened(frame, i, *current);
            switch (i.kind) {
            case Kind::Brain:
                brain = i.text;
                record = i.record;
                world->setBrain(makeBrain(brain, record, world->scenario(), seed));
                break;
            case Kind::Schedule:
                options.schedule = i.schedule;
                if (!build(scenario, seed)) return false;
                break;
            case Kind::Reset:
                if (!build(scenario, i.seed ? i.seed : seed)) return false;
                break;
            case Kind::Load:
                if (!build(i.scenario, i.scenario->params.seed)) return false;
                break;
            default: break;
            }
        }
        // The last world ends where the record ends; earlier ones where their rebuild was.
        const bool last = next >= count;
        if (last && world->state().frame >= run.endFrame) {
            if (continued) *continued = std::move(world);
            return true;
        }
        if (!last && run.interventions[next].first < world->state().frame) {
            *error = "frame " + std::to_string(run.interventions[next].first) +
                     ": interventions out of order (the world is already at frame " +
                     std::to_string(world->state().frame) + ")";
            return false;
        }
        world->step();
        if (sink.frameDone) sink.frameDone(*world);
    }
}

} // namespace crowd::sim
