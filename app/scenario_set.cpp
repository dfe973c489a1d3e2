#include "app/scenario_set.h"

namespace crowd::app {

using Json = nlohmann::ordered_json;

namespace {

/// The path's steps: a JSON pointer's reference tokens (~1 is '/', ~0 is '~'), or a dotted
/// path's names.
bool stepsOf(const std::string& key, std::vector<std::string>* steps, std::string* error) {
    steps->clear();
    if (key.empty()) return *error = "an empty key", false;
    if (key[0] == '/') {
        for (size_t b = 1;;) {
            const size_t e = key.find('/', b);
            std::string t = key.substr(b, e == std::string::npos ? std::string::npos : e - b);
            for (size_t i = 0; (i = t.find('~', i)) != std::string::npos; ++i) {
                if (i + 1 >= t.size() || (t[i + 1] != '0' && t[i + 1] != '1'))
                    return *error = "'~' in a JSON pointer must be ~0 or ~1", false;
                t.replace(i, 2, t[i + 1] == '1' ? "/" : "~");
            }
            steps->push_back(std::move(t));
            if (e == std::string::npos) break;
            b = e + 1;
        }
    } else {
        for (size_t b = 0;;) {
            const size_t e = key.find('.', b);
            steps->push_back(key.substr(b, e == std::string::npos ? std::string::npos : e - b));
            if (steps->back().empty()) return *error = "an empty name in the dotted path", false;
            if (e == std::string::npos) break;
            b = e + 1;
        }
    }
    return true;
}

bool isIndex(const std::string& s) {
    if (s.empty() || s.size() > 9) return false;
    for (char c : s)
        if (c < '0' || c > '9') return false;
    return s.size() == 1 || s[0] != '0';
}

} // namespace

bool applySets(Json& doc, const std::vector<std::string>& sets, std::string* error) {
    for (const std::string& set : sets) {
        const size_t eq = set.find('=');
        auto fail = [&](const std::string& why) {
            *error = "--set " + set + ": " + why;
            return false;
        };
        if (eq == std::string::npos || eq == 0) return fail("expected KEY=VALUE");
        const std::string key = set.substr(0, eq), text = set.substr(eq + 1);
        std::vector<std::string> steps;
        std::string why;
        if (!stepsOf(key, &steps, &why)) return fail(why);
        Json value = Json::parse(text, nullptr, false);
        if (value.is_discarded()) value = text; // plain text: a string
        Json* at = &doc;
        std::string walked;
        for (size_t k = 0; k < steps.size(); ++k) {
            const std::string& s = steps[k];
            const bool last = k + 1 == steps.size();
            walked += "/" + s;
            if (at->is_object()) {
                if (!last && !at->contains(s)) return fail(walked + " does not exist");
                at = &(*at)[s];
            } else if (at->is_array()) {
                if (!isIndex(s)) return fail(walked + ": an array needs an index, got '" + s + "'");
                const size_t i = std::stoul(s);
                if (i > at->size() || (!last && i == at->size()))
                    return fail(walked + ": index " + s + " is past the end (" + std::to_string(at->size()) + " elements)");
                if (i == at->size()) at->push_back(nullptr);
                at = &(*at)[i];
            } else {
                return fail(walked.substr(0, walked.rfind('/')) + " is a value, not an object or an array");
            }
        }
        *at = std::move(value);
    }
    return true;
}

} // namespace crowd::app
