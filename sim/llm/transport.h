// HTTP transport of the LLM brain (DESIGN §7, §8): libcurl's multi interface on one worker
// thread. Bounded concurrency over several endpoints, each with its own limit, a new
// request going to the least loaded; connect and total timeouts; retries with exponential
// backoff and jitter on 429, 5xx, timeouts and dropped connections, honouring Retry-After;
// TLS peer and host verification always on. Destruction cancels everything in flight.
//
// Thread rule: submit(), poll() and the accessors are called from one thread (the sim
// thread); the worker never touches anything outside this object.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/llm/config.h"

namespace crowd::llm {

/// How a request ended.
enum class Outcome {
    Ok,        ///< HTTP 2xx; body holds the reply.
    HttpError, ///< A non-2xx status that is not retried, or retries ran out on one.
    Timeout,   ///< Connect or total timeout on the last attempt.
    Network,   ///< Connection refused, dropped, reset, TLS failure... on the last attempt.
};
const char* outcomeName(Outcome o);

/// A finished request.
struct TransportResult {
    uint64_t job = 0;        ///< As returned by submit().
    Outcome outcome = Outcome::Network;
    long status = 0;         ///< HTTP status of the last attempt, 0 without a response.
    std::string body;        ///< Response body of the last attempt.
    std::string error;       ///< What went wrong (never contains the API key).
    int attempts = 0;        ///< 1 + retries.
    int endpoint = -1;       ///< Index into the endpoints, of the last attempt.
    double seconds = 0;      ///< Submit to finish, including backoff [s].
};

class Transport {
public:
    /// Starts the worker. The config must have passed LlmConfig::check().
    explicit Transport(const LlmConfig& config);
    /// Cancels every request in flight or waiting and joins the worker.
    ~Transport();
    Transport(const Transport&) = delete;
    Transport& operator=(const Transport&) = delete;

    /// Queues a POST of `body` to {endpoint}/chat/completions. Returns the job id.
    uint64_t submit(std::string body);
    /// Moves the finished requests into `out` (appending), in finishing order.
    void poll(std::vector<TransportResult>& out);
    /// Requests submitted and not yet handed out by poll().
    int outstanding() const;
    /// Retries made so far (all requests).
    int64_t retries() const;
    /// Requests in flight per endpoint now (for the UI and bench).
    std::vector<int> inFlight() const;
    /// CPU time the worker thread has used so far [s] (bench: client cost per request).
    double workerCpuSeconds() const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

/// Asks {endpoint}/models once (a few seconds at most) so a run with a wrong URL, a refused
/// key or a missing model fails at start with a clear message. Returns false with `error`
/// set when the server cannot be used; `warning` is set when it answered but does not list
/// `models` (some servers list models differently, so that is not fatal).
bool probeEndpoint(const LlmConfig& config, const Endpoint& ep, std::string* error, std::string* warning);

} // namespace crowd::llm
