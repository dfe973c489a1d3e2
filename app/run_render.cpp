#include "app/run_render.h"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>

#include "render/video.h"
#include "render/vision.h"

namespace crowd::app {

namespace fs = std::filesystem;

namespace {
bool parseSize(Args& args, const std::string& flag, int& w, int& h) {
    const std::string v = args.value(flag);
    if (!args.ok()) return false;
    int a = 0, b = 0;
    char tail = 0;
    if (std::sscanf(v.c_str(), "%dx%d%c", &a, &b, &tail) != 2 || a < 16 || b < 16 || a > 4096 || b > 4096) {
        args.fail(flag + " expects WIDTHxHEIGHT in pixels, each 16..4096, got '" + v + "'");
        return false;
    }
    w = a;
    h = b;
    return true;
}
} // namespace

bool RenderFlags::parse(Args& args) {
    if (args.flag("--video")) video = true;
    else if (args.flag("--video-every")) videoEvery = args.integer("--video-every", 1, 1000000);
    else if (args.flag("--vision")) vision = true;
    else if (args.flag("--save-views")) saveViews = vision = true;
    else if (args.flag("--view-size")) parseSize(args, "--view-size", viewWidth, viewHeight), viewSizeSet = true;
    else if (args.flag("--video-size")) parseSize(args, "--video-size", videoWidth, videoHeight);
    else if (args.flag("--video-follow")) videoFollow = args.integer("--video-follow", 0, INT32_MAX), video = true;
    else if (args.flag("--video-preset"))
        videoPreset = args.choice("--video-preset", {"ultrafast", "superfast", "veryfast", "faster", "fast", "medium",
                                                     "slow", "slower", "veryslow"});
    else if (args.flag("--video-color")) videoColor = args.choice("--video-color", {"role", "state", "group", "mbti"});
    else if (args.flag("--view-fov")) viewFov = float(args.integer("--view-fov", 1, 160));
    else return false;
    return true;
}

std::vector<OptionHelp> RenderFlags::help() {
    return {
        {"--video", "write video.mp4 of the run through ffmpeg (frames/frame_*.png without ffmpeg)"},
        {"--video-every N", "one video frame every N simulation frames"},
        {"--video-size WxH", "video frame size (default 1280x720)"},
        {"--video-color role|state|group|mbti", "what the agents' colours show (mbti: a hue per temperament)"},
        {"--video-follow ID", "the camera follows agent ID (implies --video)"},
        {"--video-preset P", "libx264's speed: ultrafast .. veryslow (default veryfast)"},
        {"--vision", "render every agent's first-person view at each decision tick"},
        {"--save-views", "also write the views as PNG files (implies --vision)"},
        {"--view-size WxH", "first-person view size (default 160x120)"},
        {"--view-fov DEG", "first-person field of view (1..160 degrees; default: the perception's)"},
    };
}

namespace {
/// Index of the agent with scenario id `id`, or -1.
int agentIndex(const sim::Scenario& sc, int64_t id) {
    for (size_t i = 0; i < sc.agents.size(); ++i)
        if (sc.agents[i].id == id) return int(i);
    return -1;
}
} // namespace

bool RenderFlags::check(const sim::Scenario& sc, std::string* error) const {
    if (videoFollow < 0 || agentIndex(sc, videoFollow) >= 0) return true;
    if (error) {
        // Agents are ordered by id (Scenario::agents).
        std::string e = "--video-follow: no agent with id ";
        e.append(std::to_string(videoFollow)).append(" in '").append(sc.name).append("' (");
        if (sc.agents.empty()) e.append("it has no agents)");
        else
            e.append("agent ids ").append(std::to_string(sc.agents.front().id)).append("..")
                .append(std::to_string(sc.agents.back().id)).append(")");
        *error = e;
    }
    return false;
}

RunRendering::~RunRendering() = default;

std::unique_ptr<RunRendering> RunRendering::create(const RenderFlags& flags, const sim::Scenario& sc,
                                                   sim::World& world, const std::string& dir, std::string* error) {
    std::unique_ptr<RunRendering> r(new RunRendering);
    r->mFlags = flags;
    if (flags.vision) {
        render::VisionOptions vo;
        vo.width = flags.viewWidth;
        vo.height = flags.viewHeight;
        vo.fovDeg = flags.viewFov;
        if (flags.saveViews) vo.saveDir = (fs::path(dir) / "views").string();
        r->mVision = render::VisionRenderer::create(vo, error);
        if (!r->mVision) return nullptr;
        r->mVision->setEnvironment(sc.envMesh); // the glTF environment, when the scene has one
        // The rule brain reads no images: they are encoded only when kept (saveDir) or when
        // the mind is a vision-capable model (flags.images).
        world.setViewSource(r->mVision, flags.images);
    }
    if (flags.video) {
        render::VideoOptions o;
        o.width = flags.videoWidth;
        o.height = flags.videoHeight;
        o.preset = flags.videoPreset;
        o.scene.goals = true;
        o.scene.colorBy = flags.videoColor == "state" ? render::ColorBy::State
                        : flags.videoColor == "group" ? render::ColorBy::Group
                        : flags.videoColor == "mbti"  ? render::ColorBy::Mbti : render::ColorBy::Role;
        // Locations are named already (the museum names them after the paintings).
        o.scene.objectLabels = false;
        o.scene.outerWallHeight = 1.0f;
        o.scene.env = sc.envMesh;
        o.followAgent = flags.videoFollow >= 0 ? agentIndex(sc, flags.videoFollow) : -1;
        const int fps = std::max<int>(1, int(sc.params.fps / flags.videoEvery));
        r->mVideo = render::VideoRecorder::create(dir, sc.bounds, fps, o, error);
        if (!r->mVideo) return nullptr;
        if (!r->mVideo->writer().usingFfmpeg())
            std::fprintf(stderr, "crowdsim run: ffmpeg not found on PATH; the video is written as PNG frames "
                                 "into %s/\n", r->mVideo->writer().output().c_str());
    }
    return r;
}

bool RunRendering::afterFrame(const sim::Scenario& sc, const sim::SimState& s, std::string* error) {
    if (!mVideo || s.frame % mFlags.videoEvery != 0) return true;
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = mVideo->addFrame(sc, s, error);
    mVideoMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return ok;
}

bool RunRendering::finish(nlohmann::ordered_json& summary, std::string* error) {
    bool ok = true;
    if (mVideo) {
        ok = mVideo->finish(error);
        const auto& w = mVideo->writer();
        summary["video"] = {{"output", fs::path(w.output()).filename().string()},
                            {"format", w.usingFfmpeg() ? "mp4" : "png frames"},
                            {"frames", w.frames()},
                            {"every", mFlags.videoEvery},
                            {"render_ms", mVideoMs}};
    }
    if (mVision)
        summary["vision"] = {{"views", mVision->viewsRendered()},
                             {"size", std::to_string(mVision->options().width) + "x" +
                                          std::to_string(mVision->options().height)},
                             {"saved", mFlags.saveViews ? "views/" : ""}};
    return ok;
}

std::string RunRendering::outputs() const {
    std::string s;
    if (mVideo) s += mVideo->writer().usingFfmpeg() ? ", video.mp4" : ", frames/";
    if (mFlags.saveViews) s += ", views/";
    return s;
}

} // namespace crowd::app
