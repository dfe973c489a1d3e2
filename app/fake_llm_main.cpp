// crowdsim-fake-llm: the project's test LLM server as a program, to try `--brain llm`
// without a model. Answers every chat completion with a schema-valid object drawn from the
// request's own schema, after a set latency, with an optional share of faulty replies.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <string>
#include <thread>

#include "app/args.h"
#include "tests/llm/fake_server.h"

namespace {
volatile std::sig_atomic_t gStop = 0;
extern "C" void onSignal(int) { gStop = 1; }
} // namespace

int main(int argc, char** argv) {
    crowd::app::Args args(argc - 1, argv + 1);
    crowd::test::FakeLlmOptions opt;
    while (args.ok() && !args.done()) {
        if (args.flag("--latency-ms")) opt.latencyMs = int(args.integer("--latency-ms", 0, 600000));
        else if (args.flag("--fault-percent")) opt.faultRate = double(args.integer("--fault-percent", 0, 100)) / 100;
        else if (args.flag("--seed")) opt.seed = uint64_t(args.integer("--seed", 0, INT64_MAX));
        else args.fail("unknown option " + args.peek());
    }
    if (!args.ok()) {
        std::fprintf(stderr, "crowdsim-fake-llm: %s\nusage: crowdsim-fake-llm [--latency-ms L] [--fault-percent P] [--seed S]\n",
                     args.error().c_str());
        return 2;
    }
    crowd::test::FakeLlmServer server(opt);
    std::printf("OPENAI_BASE_URL=%s\n", server.baseUrl().c_str());
    std::printf("serving models fake-model and fake-vision; Ctrl-C stops\n");
    std::fflush(stdout);
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    while (!gStop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::printf("served %d requests\n", server.requests());
    return 0;
}
