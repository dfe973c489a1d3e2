#include "app/llm_cli.h"

#include <cstdio>
#include <cstdlib>

#include "app/data_dir.h"

namespace crowd::app {

namespace {

double number(Args& args, const std::string& flag, double lo, double hi) {
    const std::string v = args.value(flag);
    if (!args.ok()) return lo;
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end || !(x >= lo && x <= hi)) {
        args.fail(flag + " expects a number in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got '" + v + "'");
        return lo;
    }
    return x;
}

} // namespace

bool LlmOptions::parse(Args& args) {
    llm::LlmConfig& c = config;
    if (args.flag("--model")) c.dialogModel = c.movementModel = args.value("--model");
    else if (args.flag("--dialog-model")) c.dialogModel = args.value("--dialog-model");
    else if (args.flag("--movement-model")) c.movementModel = args.value("--movement-model");
    else if (args.flag("--endpoint")) {
        // The first --endpoint replaces OPENAI_BASE_URL; more add servers.
        if (!endpointFlags) c.endpoints.clear(), explicitLimit.clear(), endpointFlags = true;
        llm::Endpoint ep;
        std::string error;
        const std::string text = args.value("--endpoint");
        if (llm::parseEndpoint(text, ep, &error)) {
            c.endpoints.push_back(ep);
            explicitLimit.resize(c.endpoints.size() - 1, false);
            explicitLimit.push_back(text.find(',') != std::string::npos);
        } else {
            args.fail(error);
        }
    } else if (args.flag("--concurrency")) {
        concurrency = int(args.integer("--concurrency", 1, 1024));
    } else if (args.flag("--temperature")) c.temperature = number(args, "--temperature", 0, 2);
    else if (args.flag("--max-tokens")) {
        c.maxTokens = int(args.integer("--max-tokens", 0, 32768));
        if (args.ok() && c.maxTokens > 0 && c.maxTokens < 16) args.fail("--max-tokens expects 0 (sized per prompt) or 16..32768");
    } else if (args.flag("--context")) {
        c.contextTokens = int(args.integer("--context", 0, 10000000));
        if (args.ok() && c.contextTokens > 0 && c.contextTokens < 512) args.fail("--context expects 0 (unknown) or 512..10000000 tokens");
    } else if (args.flag("--max-reply-bytes")) c.maxReplyBytes = args.integer("--max-reply-bytes", 4096, int64_t(1) << 30);
    else if (args.flag("--max-retry-after")) c.maxRetryAfter = number(args, "--max-retry-after", 0, 3600);
    else if (args.flag("--schema-dialect")) {
        const std::string v = args.choice("--schema-dialect", {"auto", "openai", "full"});
        c.dialect = v == "openai" ? llm::SchemaDialect::OpenAI : v == "full" ? llm::SchemaDialect::Full : llm::SchemaDialect::Auto;
    } else if (args.flag("--perception")) {
        const std::string v = args.choice("--perception", {"auto", "text", "image", "both"});
        c.perception = v == "text" ? llm::PerceptionMode::Text : v == "image" ? llm::PerceptionMode::Image
                       : v == "both" ? llm::PerceptionMode::Both : llm::PerceptionMode::Auto;
    } else if (args.flag("--llm-image-size")) {
        const std::string v = args.value("--llm-image-size");
        if (std::sscanf(v.c_str(), "%dx%d", &c.imageWidth, &c.imageHeight) != 2 || c.imageWidth < 16 || c.imageHeight < 16 ||
            c.imageWidth > 4096 || c.imageHeight > 4096)
            args.fail("--llm-image-size expects WxH with each side in 16..4096, got '" + v + "'");
    } else if (args.flag("--llm-image-detail")) c.imageDetail = args.choice("--llm-image-detail", {"low", "high", "auto"});
    else if (args.flag("--llm-seed")) c.seed = args.integer("--llm-seed", 0, INT32_MAX);
    else if (args.flag("--llm-vision")) {
        const std::string v = args.value("--llm-vision");
        if (v == "on" || v == "off") c.vision = v == "on";
        else args.fail("--llm-vision expects on or off, got '" + v + "'");
    } else if (args.flag("--structured")) {
        const std::string v = args.value("--structured");
        if (v == "json_schema") c.structured = llm::StructuredMode::JsonSchema;
        else if (v == "json_object") c.structured = llm::StructuredMode::JsonObject;
        else args.fail("--structured expects json_schema or json_object, got '" + v + "'");
    } else if (args.flag("--repair")) c.repair = true;
    else if (args.flag("--timeout")) c.totalTimeout = number(args, "--timeout", 0.05, 3600);
    else if (args.flag("--connect-timeout")) c.connectTimeout = number(args, "--connect-timeout", 0.05, 600);
    else if (args.flag("--retries")) c.maxRetries = int(args.integer("--retries", 0, 20));
    else if (args.flag("--backoff")) c.backoffBase = number(args, "--backoff", 0, 60);
    else if (args.flag("--cache")) c.cacheDir = args.value("--cache");
    else if (args.flag("--prices")) pricesFile = args.value("--prices");
    else if (args.flag("--budget")) c.budgetUsd = number(args, "--budget", 0, 1e9);
    else if (args.flag("--prompts")) c.promptDir = args.value("--prompts");
    else if (args.flag("--no-probe")) probe = false;
    else return false;
    return true;
}

bool LlmOptions::finish(std::string* error) {
    if (config.promptDir.empty()) config.promptDir = dataPath("prompts");
    explicitLimit.resize(config.endpoints.size(), false);
    for (size_t e = 0; e < config.endpoints.size(); ++e)
        if (!explicitLimit[e] && concurrency > 0) config.endpoints[e].maxInFlight = concurrency;
    if (!pricesFile.empty() && !llm::loadPrices(pricesFile, config.prices, error)) return false;
    return true;
}

const char* llmUsage() {
    return "  LLM brain (--brain llm; OPENAI_BASE_URL, OPENAI_API_KEY, CROWD_LLM_MODEL from the environment):\n"
           "    [--model M] [--dialog-model M] [--movement-model M] [--endpoint URL[,LIMIT]]...\n"
           "    [--concurrency N] [--temperature T] [--max-tokens N] [--context TOKENS] [--llm-seed S]\n"
           "    [--llm-vision on|off] [--perception auto|text|image|both] [--llm-image-size WxH]\n"
           "    [--llm-image-detail low|high|auto] [--structured json_schema|json_object]\n"
           "    [--schema-dialect auto|openai|full] [--repair] [--timeout S] [--connect-timeout S]\n"
           "    [--retries N] [--backoff S] [--max-retry-after S] [--max-reply-bytes N] [--cache DIR]\n"
           "    [--prices FILE] [--budget USD] [--prompts DIR] [--no-probe]\n"
           "  Replay (--brain replay:RUN_DIR): [--prompts DIR]\n";
}

} // namespace crowd::app
