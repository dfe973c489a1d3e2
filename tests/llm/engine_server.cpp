#include "tests/llm/engine_server.h"

#include <cerrno>
#include <csignal>
#include <cstring>

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <httplib.h>

namespace crowd::test {

EngineServer::EngineServer(const std::vector<std::string>& extra) {
    const std::string src = CROWD_SOURCE_DIR;
    std::vector<std::string> args = {"node", src + "/tools/llm-engine/server.mjs", "--model",
                                     src + "/tests/data/models/llama-2-tiny-random.gguf", "--port", "0"};
    args.insert(args.end(), extra.begin(), extra.end());
    int in[2], out[2];
    if (pipe2(in, O_CLOEXEC) != 0 || pipe2(out, O_CLOEXEC) != 0) {
        mError = std::string("pipe: ") + std::strerror(errno);
        return;
    }
    mPid = fork();
    if (mPid == 0) {
        dup2(in[0], 0);
        dup2(out[1], 1);
        std::vector<char*> argv;
        for (std::string& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        execvp("node", argv.data());
        _exit(127);
    }
    close(in[0]);
    close(out[1]);
    mStdin = in[1];
    if (mPid < 0) {
        mError = std::string("fork: ") + std::strerror(errno);
        close(out[0]);
        return;
    }
    // The ready line comes once the model is loaded (about 1.5 s; far more on a loaded machine).
    std::string line;
    char c;
    pollfd p{out[0], POLLIN, 0};
    while (line.find('\n') == std::string::npos && poll(&p, 1, 120000) > 0) {
        const ssize_t n = read(out[0], &c, 1);
        if (n <= 0) break;
        line += c;
    }
    close(out[0]);
    const std::string prefix = "OPENAI_BASE_URL=";
    if (line.rfind(prefix, 0) == 0) {
        mUrl = line.substr(prefix.size());
        while (!mUrl.empty() && (mUrl.back() == '\n' || mUrl.back() == '\r')) mUrl.pop_back();
    } else {
        mError = "tools/llm-engine/server.mjs did not start (run tools/setup.sh to install node-llama-cpp; "
                 "it needs Node.js >= 20); it printed: " + line;
    }
}

EngineServer::~EngineServer() {
    if (mStdin >= 0) close(mStdin); // the engine exits when its stdin closes
    if (mPid > 0) {
        for (int i = 0; i < 200; ++i) {
            if (waitpid(mPid, nullptr, WNOHANG) == mPid) return;
            usleep(10000);
        }
        kill(mPid, SIGKILL);
        waitpid(mPid, nullptr, 0);
    }
}

std::string EngineServer::stats() const {
    const std::string hostPort = mUrl.substr(7, mUrl.find('/', 7) - 7);
    httplib::Client cli(hostPort.substr(0, hostPort.find(':')), std::stoi(hostPort.substr(hostPort.find(':') + 1)));
    auto r = cli.Get("/stats");
    return r ? r->body : "";
}

} // namespace crowd::test
