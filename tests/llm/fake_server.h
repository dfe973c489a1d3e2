// A real OpenAI-compatible chat-completions server for tests and `crowdsim bench llm`
// (cpp-httplib on 127.0.0.1, an ephemeral port). It answers every request with a
// schema-valid JSON object drawn from the request's own response_format schema (or the
// schema quoted in the prompt, for json_object requests), after a set latency, and serves
// scripted faults: malformed JSON, schema-valid shapes with wrong names, empty content,
// 429 with Retry-After, 500, slow replies, replies slower than the client's timeout,
// connections dropped mid-body and 401 for a wrong key.
//
// Fault choice is a pure function of (seed, request body, how often that body was seen),
// so a lockstep run against it is reproducible and a retried request draws again.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace crowd::test {

enum class Fault {
    None, MalformedJson, WrongNames, EmptyContent, RateLimited, ServerError, Slow, Timeout, Drop,
    // Hostile but realistic replies (never drawn at random: allFaults() leaves them out).
    InvalidUtf8,    ///< 200; the answer's texts carry a character cut in half and stray Latin-1 bytes.
    GatewayLatin1,  ///< 502 with a Latin-1 HTML page, as a proxy in front of a server sends.
    DeepNesting,    ///< 200 with a body of 1,000,000 nested arrays.
    HugeBody,       ///< 200 with a 50 MB body.
    HugeRetryAfter, ///< 429 with Retry-After: 999999999.
    Truncated,      ///< 200, finish_reason "length", the answer cut in half.
    OutOfRange,     ///< 200, a schema-shaped answer whose numbers are far outside their limits.
    Think,          ///< 200, the answer after a <think>...</think> block, with reasoning_content.
};
const char* faultName(Fault f);
/// Every ordinary fault kind (None and the hostile kinds excepted).
std::vector<Fault> allFaults();

struct FakeLlmOptions {
    int latencyMs = 0;        ///< Added to every reply [ms].
    double faultRate = 0;     ///< Share of requests answered with a fault. [0..1]
    std::vector<Fault> faults = allFaults(); ///< Drawn from when a request faults.
    int slowMs = 150;         ///< Extra delay of a Slow reply [ms] (under the client's timeout).
    int timeoutMs = 1500;     ///< Delay of a Timeout reply [ms] (over the client's timeout).
    int retryAfterS = 1;      ///< Retry-After of a 429 [s].
    std::string requireKey;   ///< When set, requests without "Authorization: Bearer <key>" get 401.
    bool echoKey = false;     ///< Quote the Authorization header in every answer (a leaky server).
    /// Answer as llama-server (cpp-httplib) does while loading or to a wrong key: before the
    /// request body is read, keeping the connection open, so the unread body is then parsed as
    /// a new request. earlyKey: a wrong key gets 401 this way; earlyLoadingEvery N > 0: every
    /// N-th chat request gets 503 "Loading model".
    bool earlyKey = false;
    int earlyLoadingEvery = 0;
    int threads = 64;         ///< Requests served at once.
    uint64_t seed = 1;
};

class FakeLlmServer {
public:
    explicit FakeLlmServer(FakeLlmOptions options = {});
    ~FakeLlmServer();
    FakeLlmServer(const FakeLlmServer&) = delete;
    FakeLlmServer& operator=(const FakeLlmServer&) = delete;

    /// "http://127.0.0.1:PORT/v1".
    std::string baseUrl() const;
    /// Overrides the fault choice: called with the request body and its 0-based number.
    void script(std::function<Fault(const nlohmann::json& body, int n)> f);

    int requests() const;                  ///< Chat requests received.
    int imageRequests() const;             ///< Of those, requests carrying a PNG data URL image.
    std::map<Fault, int> served() const;   ///< Replies by fault.
    std::vector<std::string> authorizations() const; ///< Authorization headers seen (distinct).
    /// Each chat request in arrival order: seconds since start, and a hash of its body
    /// (equal for a retry of the same request).
    std::vector<std::pair<double, uint64_t>> arrivals() const;
    /// Early replies sent (see earlyKey), and requests that came later on a connection that
    /// had one (a client that reuses it; 0 for a correct client).
    int earlyReplies() const;
    int requestsAfterEarlyReply() const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

/// A JSON value valid against `schema` (the subset crowd_llm emits), choices from `seed`.
nlohmann::json exampleOf(const nlohmann::json& schema, uint64_t seed);

} // namespace crowd::test
