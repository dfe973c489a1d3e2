#include "tests/llm/fake_server.h"

#include "sim/core/hash.h"

#include <httplib.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

namespace crowd::test {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

const char* faultName(Fault f) {
    switch (f) {
    case Fault::None: return "none";
    case Fault::MalformedJson: return "malformed_json";
    case Fault::WrongNames: return "wrong_names";
    case Fault::EmptyContent: return "empty_content";
    case Fault::RateLimited: return "rate_limited";
    case Fault::ServerError: return "server_error";
    case Fault::Slow: return "slow";
    case Fault::Timeout: return "timeout";
    case Fault::Drop: return "drop";
    case Fault::InvalidUtf8: return "invalid_utf8";
    case Fault::GatewayLatin1: return "gateway_latin1";
    case Fault::DeepNesting: return "deep_nesting";
    case Fault::HugeBody: return "huge_body";
    case Fault::HugeRetryAfter: return "huge_retry_after";
    case Fault::Truncated: return "truncated";
    case Fault::OutOfRange: return "out_of_range";
    case Fault::Think: return "think";
    }
    return "?";
}

std::vector<Fault> allFaults() {
    return {Fault::MalformedJson, Fault::WrongNames, Fault::EmptyContent, Fault::RateLimited,
            Fault::ServerError,   Fault::Slow,       Fault::Timeout,      Fault::Drop};
}

namespace {

uint64_t fnv(const std::string& s) {
    uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    return h;
}

Json example(const Json& schema, uint64_t& state, const std::string& key) {
    auto next = [&] { return state = sim::splitmix64(state); };
    const std::string type = schema.value("type", "");
    if (schema.contains("enum")) {
        const Json& e = schema["enum"];
        return e[next() % e.size()];
    }
    if (type == "object") {
        Json o = Json::object();
        for (auto& [k, sub] : schema["properties"].items()) o[k] = example(sub, state, k);
        return o;
    }
    if (type == "array") {
        Json a = Json::array();
        const size_t maxItems = schema.contains("maxItems") ? schema["maxItems"].get<size_t>() : 3;
        const Json& items = schema["items"];
        size_t n = std::min<size_t>(maxItems, next() % 3);
        if (items.contains("enum")) n = std::min(n, items["enum"].size());
        std::set<std::string> seen;
        for (size_t i = 0; i < n * 4 && a.size() < n; ++i) {
            Json v = example(items, state, key);
            if (seen.insert(v.dump()).second) a.push_back(v);
        }
        return a;
    }
    if (type == "boolean") return next() % 4 != 0;
    if (type == "integer") return int(next() % 100);
    if (type == "number") {
        const double lo = schema.value("minimum", 0.0), hi = schema.value("maximum", 10.0);
        // Middle half of the range, rounded to hundredths: a plausible walker.
        const double u = double(next() >> 11) / double(1ull << 53);
        return std::round((lo + (hi - lo) * (0.25 + 0.5 * u)) * 100) / 100;
    }
    return "fake " + key + " " + std::to_string(next() % 1000);
}

Json schemaOf(const Json& body) {
    if (body.contains("response_format") && body["response_format"].contains("json_schema"))
        return body["response_format"]["json_schema"]["schema"];
    // json_object requests quote the schema in the system prompt between ```json fences.
    for (const Json& m : body["messages"]) {
        if (!m["content"].is_string()) continue;
        const std::string c = m["content"].get<std::string>();
        const size_t a = c.find("```json\n");
        const size_t b = a == std::string::npos ? a : c.find("\n```", a + 8);
        if (b != std::string::npos) return Json::parse(c.substr(a + 8, b - a - 8), nullptr, false);
    }
    return Json();
}

// Debian's compiled cpp-httplib listens with a backlog of 5: a burst of new connections
// (a lockstep round opening one per slot) overflows it, the kernel drops the SYNs and the
// clients retry a second later, which is the test server's artefact, not the client's.
// Linux lets listen() be called again on a listening socket to raise the backlog; find ours
// by its port.
void widenBacklog(int port) {
    for (int fd = 3; fd < 4096; ++fd) {
        sockaddr_in a{};
        socklen_t len = sizeof a;
        int listening = 0;
        socklen_t optLen = sizeof listening;
        if (getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0 || a.sin_family != AF_INET ||
            ntohs(a.sin_port) != port)
            continue;
        if (getsockopt(fd, SOL_SOCKET, SO_ACCEPTCONN, &listening, &optLen) == 0 && listening) {
            ::listen(fd, 1024);
            return;
        }
    }
}

} // namespace

Json exampleOf(const Json& schema, uint64_t seed) {
    uint64_t state = seed;
    return example(schema, state, "value");
}

struct FakeLlmServer::Impl {
    FakeLlmOptions options;
    httplib::Server server;
    std::thread thread;
    int port = 0;
    std::atomic<bool> stopping{false};
    Clock::time_point start = Clock::now();
    mutable std::mutex mutex;
    std::function<Fault(const Json&, int)> script;
    std::map<uint64_t, int> seen;
    std::map<Fault, int> served;
    std::set<std::string> auth;
    std::vector<std::pair<double, uint64_t>> arrivals;
    int requests = 0;
    int imageRequests = 0;
    std::set<std::pair<std::string, int>> earlyConnections; ///< Remote address and port of each.
    int early = 0, afterEarly = 0;
    int chatSeen = 0; ///< Chat requests seen by the pre-routing handler (early or not).

    // Runs before cpp-httplib reads the body, like llama-server's API-key and loading checks.
    httplib::Server::HandlerResponse preRouting(const httplib::Request& req, httplib::Response& res) {
        std::lock_guard lock(mutex);
        const auto conn = std::make_pair(req.remote_addr, req.remote_port);
        if (earlyConnections.count(conn)) ++afterEarly;
        if (req.path != "/v1/chat/completions") return httplib::Server::HandlerResponse::Unhandled;
        ++chatSeen;
        const bool badKey = options.earlyKey && req.get_header_value("Authorization") != "Bearer " + options.requireKey;
        const bool loading = options.earlyLoadingEvery > 0 && chatSeen % options.earlyLoadingEvery == 0;
        if (!badKey && !loading) return httplib::Server::HandlerResponse::Unhandled;
        earlyConnections.insert(conn);
        ++early;
        res.status = badKey ? 401 : 503;
        res.set_content(badKey ? R"({"error":{"code":401,"message":"Invalid API Key","type":"authentication_error"}})"
                               : R"({"error":{"code":503,"message":"Loading model","type":"unavailable_error"}})",
                        "application/json");
        return httplib::Server::HandlerResponse::Handled;
    }

    void sleepMs(int ms) {
        const auto until = Clock::now() + std::chrono::milliseconds(ms);
        while (!stopping.load() && Clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }

    Fault choose(const std::string& raw, const Json& body) {
        std::lock_guard lock(mutex);
        const int n = requests++;
        const uint64_t h = fnv(raw);
        arrivals.push_back({std::chrono::duration<double>(Clock::now() - start).count(), h});
        if (script) return script(body, n);
        const uint64_t r = sim::splitmix64(options.seed ^ h ^ sim::splitmix64(uint64_t(seen[h]++)));
        if (options.faults.empty() || double(r >> 11) / double(1ull << 53) >= options.faultRate) return Fault::None;
        return options.faults[sim::splitmix64(r) % options.faults.size()];
    }

    void chat(const httplib::Request& req, httplib::Response& res) {
        {
            std::lock_guard lock(mutex);
            auth.insert(req.get_header_value("Authorization"));
        }
        if (!options.requireKey.empty() && req.get_header_value("Authorization") != "Bearer " + options.requireKey) {
            res.status = 401;
            res.set_content(R"({"error":{"message":"Incorrect API key provided.","type":"invalid_request_error"}})", "application/json");
            return;
        }
        const Json body = Json::parse(req.body, nullptr, false);
        if (body.is_discarded() || !body.contains("messages")) {
            res.status = 400;
            res.set_content(R"({"error":{"message":"the body is not a chat completion request"}})", "application/json");
            return;
        }
        const Fault f = choose(req.body, body);
        for (const Json& m : body["messages"])
            if (m["content"].is_array())
                for (const Json& part : m["content"])
                    if (part.value("type", "") == "image_url" &&
                        part["image_url"].value("url", "").rfind("data:image/png;base64,", 0) == 0) {
                        std::lock_guard lock(mutex);
                        ++imageRequests;
                    }
        {
            std::lock_guard lock(mutex);
            ++served[f];
        }
        sleepMs(options.latencyMs);
        const Json schema = schemaOf(body);
        Json answer = schema.is_object() ? exampleOf(schema, fnv(req.body) ^ options.seed) : Json::object();
        if (options.echoKey && answer.contains("observation"))
            answer["observation"] = "I saw " + req.get_header_value("Authorization");
        std::string content = answer.dump();
        switch (f) {
        case Fault::None: break;
        case Fault::MalformedJson: content = content.substr(0, content.size() / 2) + " ...and then I thought"; break;
        case Fault::WrongNames:
            if (answer.contains("goal")) answer["goal"] = "Nowhere Hall";
            else answer["lines"] = Json::array({{{"speaker", 99999}, {"text", "Hello, I am nobody."}}}), answer["talk"] = true;
            content = answer.dump();
            break;
        case Fault::EmptyContent: content.clear(); break;
        case Fault::RateLimited:
            res.status = 429;
            res.set_header("Retry-After", std::to_string(options.retryAfterS));
            res.set_content(R"({"error":{"message":"Rate limit reached, retry later."}})", "application/json");
            return;
        case Fault::ServerError:
            res.status = 500;
            res.set_content(R"({"error":{"message":"The server had an error."}})", "application/json");
            return;
        case Fault::Slow: sleepMs(options.slowMs); break;
        case Fault::Timeout: sleepMs(options.timeoutMs); break;
        case Fault::Drop: break;
        case Fault::InvalidUtf8:
            // A marker the raw bytes replace below (half a euro sign and a Latin-1 "ü").
            if (answer.contains("state")) answer["state"] = "MARKER";
            else answer["observation"] = "MARKER";
            break;
        case Fault::GatewayLatin1:
            res.status = 502;
            res.set_content("<html><body><h1>502 Bad Gateway</h1><p>Der Server antwortet nicht \xFC\xE4\xF6</p></body></html>",
                            "text/html; charset=iso-8859-1");
            return;
        case Fault::DeepNesting:
            res.set_content(std::string(1000000, '[') + std::string(1000000, ']'), "application/json");
            return;
        case Fault::HugeBody: {
            // Streamed, so the test server itself does not hold 50 MB per request.
            const size_t total = size_t(50) << 20;
            res.set_content_provider(total, "application/json", [total](size_t offset, size_t, httplib::DataSink& sink) {
                static const std::string chunk(1 << 16, ' ');
                const size_t n = std::min(chunk.size(), total - offset);
                return sink.write(chunk.data(), n);
            });
            return;
        }
        case Fault::HugeRetryAfter:
            res.status = 429;
            res.set_header("Retry-After", "999999999");
            res.set_content(R"({"error":{"message":"Rate limit reached, retry in 31 years."}})", "application/json");
            return;
        case Fault::Truncated: content = content.substr(0, content.size() / 2); break;
        case Fault::OutOfRange:
            if (answer.contains("steering"))
                for (auto& [k, v] : answer["steering"].items()) v = k == "max_force" ? -40.0 : 1e6;
            content = answer.dump();
            break;
        case Fault::Think: content = "<think>Let me think {about} it.</think>\n" + content; break;
        }
        const char* finish = f == Fault::Truncated ? "length" : "stop";
        Json message{{"role", "assistant"}, {"content", content}};
        if (f == Fault::Think) message["reasoning_content"] = "Let me think about it.";
        if (f == Fault::InvalidUtf8) {
            // nlohmann refuses to dump invalid UTF-8, so the reply is put together by hand.
            Json reply{{"id", "chatcmpl-fake"}, {"object", "chat.completion"}, {"created", 0}, {"model", body.value("model", "")},
                       {"choices", Json::array({{{"index", 0}, {"message", {{"role", "assistant"}, {"content", "CONTENT"}}},
                                                 {"finish_reason", "stop"}}})}};
            std::string text = reply.dump();
            std::string escaped = Json(answer.dump()).dump(); // the answer as a JSON string, quotes included
            escaped.replace(escaped.find("MARKER"), 6, "cut \xE2\x82 and \xFC here");
            text.replace(text.find("\"CONTENT\""), 9, escaped);
            res.set_content(text, "application/json");
            return;
        }
        const Json reply{{"id", "chatcmpl-fake"},
                         {"object", "chat.completion"},
                         {"created", 0},
                         {"model", body.value("model", "")},
                         {"choices", Json::array({{{"index", 0}, {"message", message}, {"finish_reason", finish}}})},
                         {"usage", {{"prompt_tokens", int(req.body.size() / 4)},
                                    {"completion_tokens", int(content.size() / 4)},
                                    {"total_tokens", int(req.body.size() / 4 + content.size() / 4)}}}};
        const std::string text = reply.dump();
        if (f == Fault::Drop) {
            // Promise the whole body, send half, then hang up.
            res.set_content_provider(text.size(), "application/json", [text](size_t, size_t, httplib::DataSink& sink) {
                sink.write(text.data(), text.size() / 2);
                return false;
            });
            return;
        }
        res.set_content(text, "application/json");
    }
};

FakeLlmServer::FakeLlmServer(FakeLlmOptions options) : mImpl(std::make_unique<Impl>()) {
    Impl& m = *mImpl;
    m.options = std::move(options);
    const int threads = m.options.threads;
    m.server.new_task_queue = [threads] { return new httplib::ThreadPool(size_t(threads)); };
    m.server.set_keep_alive_max_count(100000);
    m.server.set_pre_routing_handler([&m](const httplib::Request& q, httplib::Response& r) { return m.preRouting(q, r); });
    m.server.Post("/v1/chat/completions", [&m](const httplib::Request& q, httplib::Response& r) { m.chat(q, r); });
    m.server.Get("/v1/models", [&m](const httplib::Request& q, httplib::Response& r) {
        // llama-server's /models answers whatever the key (earlyKey emulates it).
        if (!m.options.requireKey.empty() && !m.options.earlyKey &&
            q.get_header_value("Authorization") != "Bearer " + m.options.requireKey) {
            r.status = 401;
            r.set_content(R"({"error":{"message":"Incorrect API key provided."}})", "application/json");
            return;
        }
        r.set_content(R"({"object":"list","data":[{"id":"fake-model","object":"model"},{"id":"fake-vision","object":"model"}]})",
                      "application/json");
    });
    m.port = m.server.bind_to_any_port("127.0.0.1");
    widenBacklog(m.port);
    m.thread = std::thread([&m] { m.server.listen_after_bind(); });
    while (!m.server.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

FakeLlmServer::~FakeLlmServer() {
    mImpl->stopping.store(true);
    mImpl->server.stop();
    mImpl->thread.join();
}

std::string FakeLlmServer::baseUrl() const { return "http://127.0.0.1:" + std::to_string(mImpl->port) + "/v1"; }

void FakeLlmServer::script(std::function<Fault(const Json&, int)> f) {
    std::lock_guard lock(mImpl->mutex);
    mImpl->script = std::move(f);
}

int FakeLlmServer::requests() const {
    std::lock_guard lock(mImpl->mutex);
    return mImpl->requests;
}

int FakeLlmServer::imageRequests() const {
    std::lock_guard lock(mImpl->mutex);
    return mImpl->imageRequests;
}

std::map<Fault, int> FakeLlmServer::served() const {
    std::lock_guard lock(mImpl->mutex);
    return mImpl->served;
}

std::vector<std::string> FakeLlmServer::authorizations() const {
    std::lock_guard lock(mImpl->mutex);
    return {mImpl->auth.begin(), mImpl->auth.end()};
}

int FakeLlmServer::earlyReplies() const {
    std::lock_guard lock(mImpl->mutex);
    return mImpl->early;
}

int FakeLlmServer::requestsAfterEarlyReply() const {
    std::lock_guard lock(mImpl->mutex);
    return mImpl->afterEarly;
}

std::vector<std::pair<double, uint64_t>> FakeLlmServer::arrivals() const {
    std::lock_guard lock(mImpl->mutex);
    return mImpl->arrivals;
}

} // namespace crowd::test
