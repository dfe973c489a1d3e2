#include "llm/transport.h"

#include <curl/curl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <random>
#include <thread>

#include <time.h>

#include <nlohmann/json.hpp>

#include "llm/untrusted.h"

namespace crowd::llm {

using Clock = std::chrono::steady_clock;

const char* outcomeName(Outcome o) {
    switch (o) {
    case Outcome::Ok: return "ok";
    case Outcome::HttpError: return "http_error";
    case Outcome::Timeout: return "timeout";
    case Outcome::Network: return "network";
    case Outcome::TooLarge: return "reply_too_large";
    }
    return "?";
}

namespace {

// Where a transfer's reply goes: the body up to the cap, and whether the status line said
// the connection must not carry another request.
struct Sink {
    std::string* body = nullptr;
    int64_t cap = 0;
    bool tooLarge = false;
    CURL* easy = nullptr;
};

size_t appendBody(char* data, size_t size, size_t n, void* user) {
    Sink& s = *static_cast<Sink*>(user);
    if (int64_t(s.body->size() + size * n) > s.cap) {
        s.tooLarge = true;
        return 0; // curl aborts the transfer (CURLE_WRITE_ERROR) and closes the connection
    }
    s.body->append(data, size * n);
    return size * n;
}

// llama-server (cpp-httplib) answers 401 and 503 before reading the request body and keeps
// the connection open; it then reads the rest of our body as a new request, and the next
// request on that connection gets the answer to that garbage. So a connection that gave
// anything but 2xx is never used again. The status line is the first header curl hands us,
// and reuse_forbid is read when the transfer is done, so setting it here takes effect.
size_t onHeader(char* data, size_t size, size_t n, void* user) {
    Sink& s = *static_cast<Sink*>(user);
    const std::string_view line(data, size * n);
    if (line.rfind("HTTP/", 0) == 0) {
        const size_t sp = line.find(' ');
        const char c = sp != std::string_view::npos && sp + 1 < line.size() ? line[sp + 1] : '0';
        if (c != '2' && c != '1') curl_easy_setopt(s.easy, CURLOPT_FORBID_REUSE, 1L);
    }
    return size * n;
}

void initCurlOnce() {
    static std::once_flag once;
    std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

// The options every request shares: timeouts, TLS verification, no signals (threads).
void commonOptions(CURL* h, const LlmConfig& c, curl_slist* headers, Sink* sink) {
    sink->easy = h;
    sink->cap = c.maxReplyBytes;
    curl_easy_setopt(h, CURLOPT_HTTPHEADER, headers);
    curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, appendBody);
    curl_easy_setopt(h, CURLOPT_WRITEDATA, sink);
    curl_easy_setopt(h, CURLOPT_HEADERFUNCTION, onHeader);
    curl_easy_setopt(h, CURLOPT_HEADERDATA, sink);
    curl_easy_setopt(h, CURLOPT_CONNECTTIMEOUT_MS, long(c.connectTimeout * 1000));
    curl_easy_setopt(h, CURLOPT_TIMEOUT_MS, long(c.totalTimeout * 1000));
    curl_easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(h, CURLOPT_SSL_VERIFYPEER, 1L);
    curl_easy_setopt(h, CURLOPT_SSL_VERIFYHOST, 2L);
    curl_easy_setopt(h, CURLOPT_PROTOCOLS_STR, "http,https");
    // A server that claims a huge body is refused before it sends it.
    curl_easy_setopt(h, CURLOPT_MAXFILESIZE_LARGE, curl_off_t(c.maxReplyBytes));
}

curl_slist* headersFor(const LlmConfig& c) {
    curl_slist* h = curl_slist_append(nullptr, "Content-Type: application/json");
    // Large bodies (images) would otherwise wait up to a second for "100 Continue".
    h = curl_slist_append(h, "Expect:");
    if (!c.apiKey.empty()) h = curl_slist_append(h, ("Authorization: Bearer " + c.apiKey).c_str());
    return h;
}

// Every secret of the config: the key (a server may echo it) and what the endpoint URLs
// carry (user-info, query values), so no message, record or screen ever shows them.
std::vector<std::string> secretsOf(const LlmConfig& c) {
    std::vector<std::string> s{c.apiKey};
    for (const Endpoint& ep : c.endpoints)
        for (std::string& x : urlSecrets(ep.baseUrl)) s.push_back(std::move(x));
    return s;
}

std::string statusMessage(long status, const std::string& body) {
    std::string m = "HTTP " + std::to_string(status);
    // The server's text for a refused key may quote part of it (OpenAI masks the middle):
    // leave it out.
    if (status == 401 || status == 403) return m + " (the server refused the API key: check OPENAI_API_KEY)";
    if (status == 404) m += " (wrong base URL or model name?)";
    m += serverMessage(body);
    return m;
}

} // namespace

std::string serverMessage(const std::string& body) {
    const auto j = parseUntrusted(body);
    if (j.is_object() && j.contains("error")) {
        const auto& e = j["error"];
        const std::string text = e.is_object() && e.contains("message") && e["message"].is_string() ? e["message"].get<std::string>()
                                 : e.is_string() ? e.get<std::string>() : e.dump();
        return ": " + utf8Cut(text, 300);
    }
    if (!body.empty()) return ": " + utf8Cut(utf8Sanitize(body), 200);
    return "";
}

struct Transport::Impl {
    LlmConfig config;
    Clock::time_point created = Clock::now();
    std::vector<std::string> secrets;
    curl_slist* headers = nullptr;
    CURLM* multi = nullptr;

    struct Job {
        uint64_t id = 0;
        std::string body;           ///< Kept alive while curl sends it.
        std::string reply;
        Sink sink;
        CURL* easy = nullptr;
        int endpoint = -1;
        int attempts = 0;
        Clock::time_point submitted, due;
        Clock::time_point started{}; ///< Of the first attempt (after waiting for a free slot).
    };

    // Shared with the sim thread.
    mutable std::mutex mutex;
    std::deque<std::unique_ptr<Job>> incoming;
    std::vector<TransportResult> done;
    std::vector<int> loadShared;
    std::atomic<int64_t> retries{0};
    std::atomic<bool> stop{false};
    std::atomic<int64_t> cpuNs{0};
    int outstanding = 0; ///< Sim thread only.
    uint64_t nextJob = 1;

    // Worker only.
    std::deque<std::unique_ptr<Job>> waiting;
    std::vector<std::unique_ptr<Job>> running;
    std::vector<int> load;
    std::mt19937_64 jitter{0x6a09e667f3bcc908ull};
    std::thread worker;

    int pickEndpoint() const {
        int best = -1;
        double bestLoad = 2;
        for (size_t e = 0; e < config.endpoints.size(); ++e) {
            const double l = double(load[e]) / config.endpoints[e].maxInFlight;
            if (load[e] < config.endpoints[e].maxInFlight && l < bestLoad) best = int(e), bestLoad = l;
        }
        return best;
    }

    void start(std::unique_ptr<Job> job, int ep) {
        if (job->attempts == 0) job->started = Clock::now();
        job->endpoint = ep;
        job->reply.clear();
        ++job->attempts;
        CURL* h = curl_easy_init();
        job->easy = h;
        const std::string url = joinUrl(config.endpoints[size_t(ep)].baseUrl, "/chat/completions");
        curl_easy_setopt(h, CURLOPT_URL, url.c_str());
        curl_easy_setopt(h, CURLOPT_POST, 1L);
        curl_easy_setopt(h, CURLOPT_POSTFIELDS, job->body.c_str());
        curl_easy_setopt(h, CURLOPT_POSTFIELDSIZE_LARGE, curl_off_t(job->body.size()));
        job->sink = Sink{};
        job->sink.body = &job->reply;
        commonOptions(h, config, headers, &job->sink);
        curl_easy_setopt(h, CURLOPT_PRIVATE, job.get());
        ++load[size_t(ep)];
        curl_multi_add_handle(multi, h);
        running.push_back(std::move(job));
    }

    void finished(CURL* h, CURLcode code) {
        Job* raw = nullptr;
        curl_easy_getinfo(h, CURLINFO_PRIVATE, reinterpret_cast<char**>(&raw));
        auto it = std::find_if(running.begin(), running.end(), [&](const auto& j) { return j.get() == raw; });
        std::unique_ptr<Job> job = std::move(*it);
        running.erase(it);
        --load[size_t(job->endpoint)];
        long status = 0;
        curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &status);
        curl_off_t retryAfter = -1;
        curl_easy_getinfo(h, CURLINFO_RETRY_AFTER, &retryAfter);
        curl_multi_remove_handle(multi, h);
        curl_easy_cleanup(h);
        job->easy = nullptr;

        TransportResult r;
        r.job = job->id;
        r.status = status;
        r.attempts = job->attempts;
        r.endpoint = job->endpoint;
        bool retryable = false;
        if (job->sink.tooLarge || code == CURLE_FILESIZE_EXCEEDED) {
            r.outcome = Outcome::TooLarge;
            r.error = "the reply is larger than --max-reply-bytes (" + std::to_string(config.maxReplyBytes) + " bytes) from " +
                      redactUrl(config.endpoints[size_t(job->endpoint)].baseUrl);
            job->reply.clear(); // never kept, never logged
        } else if (code == CURLE_OK && status >= 200 && status < 300) {
            r.outcome = Outcome::Ok;
        } else if (code == CURLE_OK) {
            r.outcome = Outcome::HttpError;
            r.error = statusMessage(status, job->reply);
            retryable = status == 429 || status == 408 || status >= 500;
        } else {
            r.outcome = code == CURLE_OPERATION_TIMEDOUT ? Outcome::Timeout : Outcome::Network;
            r.error = std::string(curl_easy_strerror(code)) + " (" + redactUrl(config.endpoints[size_t(job->endpoint)].baseUrl) + ")";
            retryable = code != CURLE_UNSUPPORTED_PROTOCOL && code != CURLE_URL_MALFORMAT &&
                        code != CURLE_PEER_FAILED_VERIFICATION && code != CURLE_SSL_CACERT_BADFILE;
        }
        if (retryable && job->attempts <= config.maxRetries && !stop.load()) {
            // Exponential backoff with full jitter in [0.5, 1.5) of the step; a server's
            // Retry-After wins when it asks for longer.
            const double step = std::min(config.backoffMax, config.backoffBase * std::ldexp(1.0, job->attempts - 1));
            double delay = step * std::uniform_real_distribution<double>(0.5, 1.5)(jitter);
            // A server's Retry-After wins when it asks for longer, up to --max-retry-after: a
            // gateway that says "come back in 30 years" must not hang the run.
            if (retryAfter >= 0) delay = std::max(delay, std::min(double(retryAfter), config.maxRetryAfter));
            job->due = Clock::now() + std::chrono::microseconds(int64_t(delay * 1e6));
            ++retries;
            waiting.push_back(std::move(job));
            return;
        }
        // Any bytes may come back (a model's text cut mid-character, a gateway's Latin-1
        // page): from here on the body is UTF-8, so JSON, logs and the screen take it.
        r.body = utf8Valid(job->reply) ? std::move(job->reply) : utf8Sanitize(job->reply);
        scrubSecrets(r.body, secrets);
        scrubSecrets(r.error, secrets);
        const Clock::time_point now = Clock::now();
        r.seconds = std::chrono::duration<double>(now - job->submitted).count();
        r.queueSeconds = std::chrono::duration<double>(job->started - job->submitted).count();
        r.submittedAt = std::chrono::duration<double>(job->submitted - created).count();
        std::lock_guard lock(mutex);
        done.push_back(std::move(r));
    }

    void run() {
        while (!stop.load()) {
            {
                std::lock_guard lock(mutex);
                while (!incoming.empty()) {
                    waiting.push_back(std::move(incoming.front()));
                    incoming.pop_front();
                }
            }
            const auto now = Clock::now();
            auto nextDue = now + std::chrono::milliseconds(100);
            // Start what is due, in submission order, while an endpoint has room.
            for (auto it = waiting.begin(); it != waiting.end();) {
                if ((*it)->due > now) {
                    nextDue = std::min(nextDue, (*it)->due);
                    ++it;
                    continue;
                }
                const int ep = pickEndpoint();
                if (ep < 0) break;
                std::unique_ptr<Job> job = std::move(*it);
                it = waiting.erase(it);
                start(std::move(job), ep);
            }
            {
                std::lock_guard lock(mutex);
                loadShared = load;
            }
            int still = 0;
            curl_multi_perform(multi, &still);
            int left = 0;
            while (CURLMsg* m = curl_multi_info_read(multi, &left))
                if (m->msg == CURLMSG_DONE) finished(m->easy_handle, m->data.result);
            const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(nextDue - Clock::now()).count();
            curl_multi_poll(multi, nullptr, 0, int(std::clamp<int64_t>(wait, 0, 100)), nullptr);
            timespec ts{};
            clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
            cpuNs.store(int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec);
        }
        for (auto& j : running) {
            curl_multi_remove_handle(multi, j->easy);
            curl_easy_cleanup(j->easy);
        }
        running.clear();
    }
};

Transport::Transport(const LlmConfig& config) : mImpl(std::make_unique<Impl>()) {
    initCurlOnce();
    Impl& m = *mImpl;
    m.config = config;
    m.secrets = secretsOf(config);
    m.headers = headersFor(config);
    m.multi = curl_multi_init();
    // Keep one open connection per slot between rounds (curl's default cache shrinks with
    // the handles attached, so a lockstep round would reconnect every time).
    long slots = 0;
    for (const Endpoint& ep : config.endpoints) slots += ep.maxInFlight;
    curl_multi_setopt(m.multi, CURLMOPT_MAXCONNECTS, slots + 4);
    m.load.assign(config.endpoints.size(), 0);
    m.loadShared = m.load;
    m.worker = std::thread([&m] { m.run(); });
}

Transport::~Transport() {
    mImpl->stop.store(true);
    curl_multi_wakeup(mImpl->multi);
    mImpl->worker.join();
    curl_multi_cleanup(mImpl->multi);
    curl_slist_free_all(mImpl->headers);
}

uint64_t Transport::submit(std::string body) {
    auto job = std::make_unique<Impl::Job>();
    job->id = mImpl->nextJob++;
    job->body = std::move(body);
    job->submitted = job->due = Clock::now();
    const uint64_t id = job->id;
    {
        std::lock_guard lock(mImpl->mutex);
        mImpl->incoming.push_back(std::move(job));
    }
    ++mImpl->outstanding;
    curl_multi_wakeup(mImpl->multi);
    return id;
}

void Transport::poll(std::vector<TransportResult>& out) {
    std::lock_guard lock(mImpl->mutex);
    mImpl->outstanding -= int(mImpl->done.size());
    for (TransportResult& r : mImpl->done) out.push_back(std::move(r));
    mImpl->done.clear();
}

double Transport::workerCpuSeconds() const { return double(mImpl->cpuNs.load()) * 1e-9; }

int Transport::outstanding() const { return mImpl->outstanding; }
int64_t Transport::retries() const { return mImpl->retries.load(); }
std::vector<int> Transport::inFlight() const {
    std::lock_guard lock(mImpl->mutex);
    return mImpl->loadShared;
}

HttpReply httpRequest(const LlmConfig& config, const std::string& url, const std::string* postBody, double timeout) {
    initCurlOnce();
    HttpReply r;
    CURL* h = curl_easy_init();
    curl_slist* headers = headersFor(config);
    std::string body;
    Sink sink;
    sink.body = &body;
    LlmConfig quick = config;
    quick.totalTimeout = std::min(config.totalTimeout, timeout);
    quick.connectTimeout = std::min(config.connectTimeout, 5.0);
    curl_easy_setopt(h, CURLOPT_URL, url.c_str());
    if (postBody) {
        curl_easy_setopt(h, CURLOPT_POST, 1L);
        curl_easy_setopt(h, CURLOPT_POSTFIELDS, postBody->c_str());
        curl_easy_setopt(h, CURLOPT_POSTFIELDSIZE_LARGE, curl_off_t(postBody->size()));
    }
    commonOptions(h, quick, headers, &sink);
    const CURLcode code = curl_easy_perform(h);
    curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &r.status);
    curl_easy_cleanup(h);
    curl_slist_free_all(headers);
    const std::vector<std::string> secrets = secretsOf(config);
    if (sink.tooLarge || code == CURLE_FILESIZE_EXCEEDED) {
        r.error = "the reply is larger than --max-reply-bytes (" + std::to_string(config.maxReplyBytes) + " bytes)";
    } else if (code != CURLE_OK) {
        r.error = curl_easy_strerror(code);
    } else {
        r.reached = true;
        r.body = utf8Sanitize(body);
        scrubSecrets(r.body, secrets);
    }
    scrubSecrets(r.error, secrets);
    return r;
}

} // namespace crowd::llm
