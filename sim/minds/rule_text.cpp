#include <algorithm>
#include <cctype>

#include "sim/minds/rule_brain_internal.h"

namespace crowd::sim::rules {

uint64_t groupKey(const std::vector<MindProfile>& members) {
    uint64_t h = 0x51ed27ull;
    for (const MindProfile& m : members) h = splitmix64(h ^ uint64_t(uint32_t(m.agent)));
    return h;
}

uint64_t linesHash(const std::vector<DialogLine>& lines) {
    uint64_t h = 0x11e5ull;
    for (const DialogLine& l : lines) h = splitmix64(h ^ uint64_t(uint32_t(l.speaker)) ^ strHash(l.text));
    return h;
}

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out)
        if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a'); // ASCII only: no locale calls
    return out;
}

std::string cat(std::initializer_list<std::string_view> parts) {
    size_t n = 0;
    for (std::string_view p : parts) n += p.size();
    std::string out;
    out.reserve(n);
    for (std::string_view p : parts) out += p;
    return out;
}

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

std::string trimmed(std::string_view s) {
    size_t b = 0, e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    while (e > b && (std::isspace(static_cast<unsigned char>(s[e - 1])) || s[e - 1] == '.' || s[e - 1] == '!'))
        --e;
    return std::string(s.substr(b, e - b));
}

std::string upperFirst(std::string s) {
    if (!s.empty()) s[0] = char(std::toupper(static_cast<unsigned char>(s[0])));
    return s;
}

std::string lowerFirst(std::string s) {
    if (s.size() >= 2 && std::isupper(static_cast<unsigned char>(s[0])) &&
        !std::isupper(static_cast<unsigned char>(s[1])))
        s[0] = char(std::tolower(static_cast<unsigned char>(s[0])));
    return s;
}

std::string gist(const std::string& description) {
    const size_t colon = description.find(':');
    std::string g = colon != std::string::npos && colon < 60 ? description.substr(colon + 1) : description;
    return lowerFirst(trimmed(g));
}

std::string placeName(const RulePhrases& w, const Scenario& sc, int loc) {
    if (loc < 0 || loc >= int(sc.locations.size())) return w.pick(Phrase::somewhere, 0);
    std::string n = sc.locations[loc].name;
    std::replace(n.begin(), n.end(), '_', ' ');
    return n;
}

std::string theLoc(const RulePhrases& w, const Scenario& sc, int loc) {
    std::string n = placeName(w, sc, loc);
    if (!n.empty() && std::islower(static_cast<unsigned char>(n[0]))) {
        Vars v;
        v.name = std::move(n);
        return say(w, Phrase::the_place, v);
    }
    return n;
}

std::string nameOf(const RulePhrases& w, const MindProfile& p) {
    if (!p.name.empty()) return p.name;
    Vars v;
    v.id = std::to_string(p.id);
    return say(w, Phrase::agent_unnamed, v);
}

std::string agentName(const RulePhrases& w, const Scenario& sc, int index) {
    if (index < 0 || index >= int(sc.agents.size())) return w.pick(Phrase::someone, 0);
    const AgentDef& a = sc.agents[index];
    if (!a.name.empty()) return a.name;
    Vars v;
    v.id = std::to_string(a.id);
    return say(w, Phrase::agent_unnamed, v);
}

std::string fill(std::string_view t, const Vars& v) {
    static constexpr struct {
        const char* key;
        const std::string Vars::*field;
    } kFields[] = {{"me", &Vars::me},         {"a", &Vars::a},           {"loc", &Vars::loc},
                   {"goal", &Vars::goal},     {"desc", &Vars::desc},     {"fact", &Vars::fact},
                   {"pref", &Vars::pref},     {"obj", &Vars::obj},       {"state", &Vars::state},
                   {"post", &Vars::post},     {"type", &Vars::type},     {"role", &Vars::role},
                   {"names", &Vars::names},   {"target", &Vars::target}, {"happened", &Vars::happened},
                   {"who", &Vars::who},       {"name", &Vars::name},     {"id", &Vars::id},
                   {"n", &Vars::n},           {"things", &Vars::things}};
    std::string out;
    out.reserve(t.size() + 48);
    for (size_t i = 0; i < t.size(); ++i) {
        const size_t close = t[i] == '{' ? t.find('}', i) : std::string_view::npos;
        if (close == std::string_view::npos) {
            out += t[i];
            continue;
        }
        const std::string k = lower(t.substr(i + 1, close - i - 1));
        const bool cap = std::isupper(static_cast<unsigned char>(t[i + 1]));
        const std::string* val = nullptr;
        std::string lowered;
        if (k == "factl") {
            lowered = lowerFirst(v.fact);
            val = &lowered;
        }
        for (const auto& f : kFields)
            if (!val && k == f.key) val = &(v.*f.field);
        if (!val) { // not a field: keep it as written
            out += t[i];
            continue;
        }
        out += cap ? upperFirst(*val) : *val;
        i = close;
    }
    return out;
}

std::string joinNames(const RulePhrases& w, const std::vector<std::string>& names) {
    std::string out;
    for (size_t k = 0; k < names.size(); ++k) {
        if (k > 0) out += w.pick(k + 1 == names.size() ? Phrase::list_last : Phrase::list_separator, 0);
        out += names[k];
    }
    return out;
}

const char* mbtiName(int mbti) { return mbti >= 0 && mbti < 16 ? kMbtiTypes[size_t(mbti)] : "XXXX"; }

} // namespace crowd::sim::rules
