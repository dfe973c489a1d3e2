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

#include "llm/config.h"

namespace crowd::llm {

/// How a request ended.
enum class Outcome {
    Ok,        ///< HTTP 2xx; body holds the reply.
    HttpError, ///< A non-2xx status that is not retried, or retries ran out on one.
    Timeout,   ///< Connect or total timeout on the last attempt.
    Network,   ///< Connection refused, dropped, reset, TLS failure... on the last attempt.
    TooLarge,  ///< The reply passed LlmConfig::maxReplyBytes; it is dropped unread (not retried).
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
    double queueSeconds = 0; ///< Of those, waiting for a free slot before the first attempt [s].
    double submittedAt = 0;  ///< When it was submitted, since the transport started [s].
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

/// The answer to one blocking request.
struct HttpReply {
    bool reached = false; ///< A complete HTTP response came back (any status).
    long status = 0;
    std::string body;     ///< UTF-8 (invalid bytes replaced), secrets scrubbed, at most maxReplyBytes.
    std::string error;    ///< Why no response came back (curl's words).
};
/// One request with the config's headers, TLS rules and reply cap, waiting at most `timeout`
/// seconds: a GET of `url`, or a POST of `*postBody`. For the start-up probe (probe.h).
HttpReply httpRequest(const LlmConfig& config, const std::string& url, const std::string* postBody, double timeout);

/// ": <the server's error message>" from an error reply body (OpenAI's {"error":{"message"}}
/// or the first 200 bytes of anything else, UTF-8-safe), or empty.
std::string serverMessage(const std::string& body);

} // namespace crowd::llm
