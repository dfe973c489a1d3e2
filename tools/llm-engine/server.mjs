#!/usr/bin/env node
// A small OpenAI-compatible chat-completions server on node-llama-cpp, written as a
// TEST TOOL: it lets the C++ test suite talk to a real inference engine (real tokenizer,
// real sampling, real grammar-constrained JSON) on 127.0.0.1.
//
// HTTP/1.1 is implemented here on `net`, not `http`, on purpose: it reproduces the
// connection behaviour of llama-server (cpp-httplib), which Node's http module hides:
//   - early error replies (401 bad key, 503 loading) are sent right after the headers
//     WITHOUT reading the request body, and the connection is kept open;
//   - bytes left on the socket (that unread body) are then parsed as the next request,
//     which then gets a 400 (or 414 for a line over 8192 bytes) with an empty body.
// See README.md for the flags and what is and is not emulated.

import net from "node:net";
import fs from "node:fs";
import path from "node:path";
import crypto from "node:crypto";
import process from "node:process";

const PROG = "llm-engine";

// ---------------------------------------------------------------- command line

const USAGE = `usage: node server.mjs --model PATH [--host 127.0.0.1] [--port 0] [--sequences 4]
       [--context-size 16384] [--api-key KEY] [--loading-seconds S] [--model-name NAME]
       [--threads 1] [--keep-alive-timeout 5] [--keep-alive-max 100]
       [--shared-context] [--drain-unread-body] [--ignore-stdin] [--verbose]`;

function fail(message, code = 1) {
    process.stderr.write(`${PROG}: ${message}\n`);
    process.exit(code);
}

function parseArgs(argv) {
    const opts = {
        model: null, host: "127.0.0.1", port: 0, sequences: 4, contextSize: 16384,
        apiKey: null, loadingSeconds: 0, modelName: null, threads: 1,
        keepAliveTimeout: 5, keepAliveMax: 100, drainUnreadBody: false,
        ignoreStdin: false, verbose: false, sharedContext: false,
    };
    const valued = {
        "--model": ["model", "path"], "--host": ["host", "string"], "--port": ["port", "port"],
        "--sequences": ["sequences", "posint"], "--context-size": ["contextSize", "posint"],
        "--api-key": ["apiKey", "string"], "--loading-seconds": ["loadingSeconds", "nonneg"],
        "--model-name": ["modelName", "string"], "--threads": ["threads", "posint"],
        "--keep-alive-timeout": ["keepAliveTimeout", "nonneg"], "--keep-alive-max": ["keepAliveMax", "posint"],
    };
    const flags = {"--shared-context": "sharedContext", "--drain-unread-body": "drainUnreadBody", "--ignore-stdin": "ignoreStdin", "--verbose": "verbose"};
    for (let i = 0; i < argv.length; i++) {
        let arg = argv[i];
        let value;
        const eq = arg.indexOf("=");
        if (arg.startsWith("--") && eq > 0) {
            value = arg.slice(eq + 1);
            arg = arg.slice(0, eq);
        }
        if (arg === "-h" || arg === "--help") {
            process.stdout.write(USAGE + "\n");
            process.exit(0);
        }
        if (arg in flags) {
            if (value !== undefined) fail(`${arg} takes no value\n${USAGE}`, 2);
            opts[flags[arg]] = true;
            continue;
        }
        if (!(arg in valued)) fail(`unknown argument '${arg}'\n${USAGE}`, 2);
        if (value === undefined) {
            if (i + 1 >= argv.length) fail(`${arg} needs a value\n${USAGE}`, 2);
            value = argv[++i];
        }
        const [key, kind] = valued[arg];
        if (kind === "port" || kind === "posint") {
            if (!/^\d+$/.test(value)) fail(`${arg} needs a whole number, got '${value}'`, 2);
            const n = Number(value);
            if (kind === "port" && n > 65535) fail(`${arg} must be 0..65535, got ${n}`, 2);
            if (kind === "posint" && n < 1) fail(`${arg} must be at least 1, got ${n}`, 2);
            opts[key] = n;
        } else if (kind === "nonneg") {
            const n = Number(value);
            if (value === "" || !Number.isFinite(n) || n < 0) fail(`${arg} needs a number >= 0, got '${value}'`, 2);
            opts[key] = n;
        } else {
            opts[key] = value;
        }
    }
    if (!opts.model) fail(`--model PATH is required\n${USAGE}`, 2);
    if (opts.apiKey === "") opts.apiKey = null;
    return opts;
}

const opts = parseArgs(process.argv.slice(2));
// node-llama-cpp runs each decode on libuv's thread pool (4 threads unless UV_THREADPOOL_SIZE
// is set in the environment; setting it from here is too late, the pool already exists).
if (opts.sequences > 4 && !process.env.UV_THREADPOOL_SIZE)
    process.stderr.write(`${PROG}: warning: --sequences ${opts.sequences} > 4: set UV_THREADPOOL_SIZE=${opts.sequences + 2} so that all of them can run at once\n`);
const modelName = opts.modelName ?? path.basename(opts.model).replace(/\.gguf$/i, "");
const log = opts.verbose ? (msg) => process.stderr.write(`${PROG}: ${msg}\n`) : () => {};

// ---------------------------------------------------------------- process lifetime

let shuttingDown = false;
let ready = false;
function shutdown(why, code = 0) {
    if (shuttingDown) return;
    shuttingDown = true;
    if (!ready && why.startsWith("stdin")) process.stderr.write(`${PROG}: ${why} before the server was ready, exiting (use --ignore-stdin to run with no stdin)\n`);
    else log(`exiting (${why})`);
    process.exit(code);
}
process.on("SIGTERM", () => shutdown("SIGTERM"));
process.on("SIGINT", () => shutdown("SIGINT"));
process.on("SIGHUP", () => shutdown("SIGHUP"));
if (!opts.ignoreStdin) {
    // A test parent keeps our stdin open; when it dies, stdin reaches EOF and we go too.
    process.stdin.on("end", () => shutdown("stdin EOF"));
    process.stdin.on("close", () => shutdown("stdin closed"));
    process.stdin.on("error", () => shutdown("stdin error"));
    process.stdin.on("data", () => {});
    process.stdin.resume();
}
process.stdout.on("error", () => {});

// ---------------------------------------------------------------- the model

if (!fs.existsSync(opts.model)) fail(`model file not found: ${opts.model}`);

const t0 = performance.now();
let nlc;
try {
    nlc = await import("node-llama-cpp");
} catch (e) {
    fail(`cannot import node-llama-cpp (run tools/setup.sh, which runs 'npm ci' in tools/llm-engine): ${e.message}`);
}
const {getLlama, LlamaLogLevel, LlamaGrammarEvaluationState} = nlc;

let llama, model;
const contexts = [];
const seqPool = [];
try {
    llama = await getLlama({
        gpu: false,
        build: "never", // never download nor build llama.cpp: use the prebuilt CPU binary
        logLevel: LlamaLogLevel.error,
        logger: (level, message) => process.stderr.write(`${PROG}: llama.cpp ${level}: ${String(message).trimEnd()}\n`),
    });
} catch (e) {
    fail(`cannot load the llama.cpp binding (is @node-llama-cpp/linux-x64 installed?): ${e.message}`);
}
try {
    model = await llama.loadModel({modelPath: path.resolve(opts.model)});
} catch (e) {
    fail(`cannot load model ${opts.model}: ${e.message}`);
}
// --context-size is the TOTAL context like llama-server's -c; each of the --sequences
// parallel slots gets an equal share (llama-server: n_ctx_slot = n_ctx / n_parallel).
const perSequenceContext = Math.floor(opts.contextSize / opts.sequences);
if (perSequenceContext < 16) fail(`--context-size ${opts.contextSize} is too small for ${opts.sequences} sequences`);
try {
    if (opts.sharedContext) {
        // one llama.cpp context, N sequences batched together in each decode
        const context = await model.createContext({
            contextSize: perSequenceContext, sequences: opts.sequences, threads: opts.threads, failedCreationRemedy: false,
        });
        contexts.push(context);
        for (let i = 0; i < opts.sequences; i++) seqPool.push(context.getSequence());
    } else {
        // default: one context per sequence, so a request's numbers never depend on what else
        // runs at the same time (batch composition changes float rounding in a shared context)
        for (let i = 0; i < opts.sequences; i++) {
            const context = await model.createContext({
                contextSize: perSequenceContext, sequences: 1, threads: opts.threads, failedCreationRemedy: false,
            });
            contexts.push(context);
            seqPool.push(context.getSequence());
        }
    }
} catch (e) {
    fail(`cannot create ${opts.sequences} sequence(s) of ${perSequenceContext} tokens: ${e.message}`);
}
const nCtx = seqPool[0].contextSize;
const loadMs = performance.now() - t0;

let modelFileSize = 0;
try { modelFileSize = fs.statSync(opts.model).size; } catch {}

// ---------------------------------------------------------------- stats

const stats = {
    connections: 0,             // TCP connections accepted
    http_requests: 0,           // request lines read (any path, including garbage lines)
    requests: 0,                // chat-completion requests parsed (request line + headers)
    completions: 0,             // chat completions answered 200
    early_errors: 0,            // 401/503 sent right after the headers, body unread
    requests_after_early_error: 0, // request lines read on a connection after an early error was sent on it
    bad_requests: 0,            // 400/414 with an empty body (unparsable request line or headers)
    in_flight: 0,
    in_flight_max: 0,
    queued: 0,
    queued_max: 0,
    errors_4xx: 0,
    errors_5xx: 0,
    client_disconnects: 0,      // completions abandoned because the client closed the connection
};

// ---------------------------------------------------------------- sequences (slots)

const freeSeqs = [...seqPool];
const waiters = []; // FIFO of {resolve, cancelled}

function acquireSequence() {
    if (freeSeqs.length > 0 && waiters.length === 0) return {promise: Promise.resolve(freeSeqs.shift()), cancel() {}};
    let entry;
    const promise = new Promise((resolve) => {
        entry = {resolve, cancelled: false};
        waiters.push(entry);
    });
    stats.queued = waiters.length;
    stats.queued_max = Math.max(stats.queued_max, stats.queued);
    return {promise, cancel() {
        entry.cancelled = true;
        const i = waiters.indexOf(entry);
        if (i >= 0) waiters.splice(i, 1);
        stats.queued = waiters.length;
    }};
}

function releaseSequence(seq) {
    while (waiters.length > 0) {
        const w = waiters.shift();
        stats.queued = waiters.length;
        if (!w.cancelled) {
            w.resolve(seq);
            return;
        }
    }
    freeSeqs.push(seq);
}

// ---------------------------------------------------------------- errors

class ApiError extends Error {
    constructor(code, message, type, extra = {}) {
        super(message);
        this.code = code;
        this.type = type;
        this.extra = extra;
    }
    body() {
        return {error: {code: this.code, message: this.message, type: this.type, ...this.extra}};
    }
}
const badRequest = (message) => new ApiError(400, message, "invalid_request_error");

// ---------------------------------------------------------------- grammars

const grammarCache = new Map(); // key -> Promise<{grammar, stopTriggers, trim}>
const GRAMMAR_CACHE_MAX = 64;

// node-llama-cpp's JSON-schema grammar ends its root rule with `"\n\n\n\n" [\n]*` and relies
// on a stop trigger of four newlines. We drop that tail so that, as with llama-server's
// grammars, the only thing allowed after the closing value is the end-of-generation token.
const NEWLINE_TAIL = / "\\n\\n\\n\\n" \[\\n\]\*$/m;

function cachedGrammar(key, make) {
    let p = grammarCache.get(key);
    if (p === undefined) {
        p = make();
        p.catch(() => grammarCache.delete(key));
        if (grammarCache.size >= GRAMMAR_CACHE_MAX) grammarCache.delete(grammarCache.keys().next().value);
        grammarCache.set(key, p);
    }
    return p;
}

// node-llama-cpp never refuses a schema: what it does not know becomes `null` or "any JSON"
// (e.g. {"type":"foo"}, {}, anyOf, allOf, a type array with "object", a "#/definitions/" ref).
// So we check and rewrite the schema first, into the subset it handles:
//   anyOf -> oneOf; allOf of one schema -> that schema; a type array -> oneOf of single types;
//   {} / true -> any JSON value; "#/definitions/x" -> "#/$defs/x".
// Keywords it does not enforce (minimum, maximum, pattern, multipleOf, ...) pass unchecked:
// see README.md for which keywords are enforced.
const SCHEMA_TYPES = new Set(["string", "number", "integer", "boolean", "null", "object", "array"]);
const UNSUPPORTED_KEYWORDS = ["not", "if", "then", "else", "patternProperties", "dependentSchemas", "dependentRequired",
    "propertyNames", "unevaluatedProperties", "unevaluatedItems", "contains"];
const ANY_SCHEMA = {oneOf: [{type: "string"}, {type: "number"}, {type: "boolean"}, {type: "null"},
    {type: "object", additionalProperties: true}, {type: "array"}]};

function normalizeSchema(schema) {
    const root = schema;
    const defsOf = (node) => ({...(node.definitions ?? {}), ...(node.$defs ?? {})});
    const fail = (where, why) => { throw badRequest(`invalid schema: ${where || "(root)"}: ${why}`); };
    const visit = (node, where, scopes) => {
        if (node === true) return ANY_SCHEMA;
        if (node === false) fail(where, "the schema 'false' matches nothing");
        if (node === null || typeof node !== "object" || Array.isArray(node)) fail(where, "a schema must be an object");
        for (const k of UNSUPPORTED_KEYWORDS) if (k in node) fail(where, `the keyword '${k}' is not supported`);
        let out = {...node};
        delete out.definitions;
        const ownDefs = defsOf(node);
        const scope = [ownDefs, ...scopes];
        if (Object.keys(ownDefs).length > 0) {
            out.$defs = {};
            for (const [k, v] of Object.entries(ownDefs)) out.$defs[k] = visit(v, `${where}/$defs/${k}`, scope);
        } else delete out.$defs;
        if ("allOf" in node) {
            if (!Array.isArray(node.allOf) || node.allOf.length !== 1) fail(where, "allOf is supported only with exactly one schema");
            const {allOf, ...rest} = out;
            return visit({...rest, ...allOf[0]}, where, scopes);
        }
        if ("anyOf" in node) {
            if ("oneOf" in node) fail(where, "both anyOf and oneOf");
            out.oneOf = node.anyOf;
            delete out.anyOf;
        }
        if ("$ref" in node) {
            const m = typeof node.$ref === "string" ? /^#\/(?:\$defs|definitions)\/([^/]+)$/.exec(node.$ref) : null;
            if (!m) fail(where, `unsupported $ref ${JSON.stringify(node.$ref)} (only "#/$defs/NAME" and "#/definitions/NAME")`);
            if (!scope.some((d) => m[1] in d)) fail(where, `$ref ${node.$ref} does not resolve`);
            return {...(out.description ? {description: out.description} : {}), ...(out.$defs ? {$defs: out.$defs} : {}), $ref: `#/$defs/${m[1]}`};
        }
        if ("oneOf" in out) {
            if (!Array.isArray(out.oneOf) || out.oneOf.length === 0) fail(where, "oneOf/anyOf must be a non-empty array");
            out.oneOf = out.oneOf.map((v, i) => visit(v, `${where}/oneOf/${i}`, scope));
            delete out.type;
            return out;
        }
        if ("enum" in node) {
            if (!Array.isArray(node.enum) || node.enum.length === 0) fail(where, "enum must be a non-empty array");
            if (node.enum.some((v) => v !== null && typeof v === "object")) fail(where, "enum values must be strings, numbers, booleans or null");
            return out;
        }
        if ("const" in node) {
            if (node.const !== null && typeof node.const === "object") fail(where, "const must be a string, number, boolean or null");
            return out;
        }
        if (!("type" in node)) return {...ANY_SCHEMA, ...(out.$defs ? {$defs: out.$defs} : {})};
        const types = Array.isArray(node.type) ? node.type : [node.type];
        if (types.length === 0) fail(where, "type must not be an empty array");
        for (const t of types) if (typeof t !== "string" || !SCHEMA_TYPES.has(t)) fail(where, `unsupported type ${JSON.stringify(t)}`);
        if (types.length > 1) {
            const {$defs, ...rest} = out;
            return {...($defs ? {$defs} : {}), oneOf: types.map((t, i) => visit({...rest, type: t}, `${where}/type/${i}`, scope))};
        }
        out.type = types[0];
        if (out.type === "object") {
            if ("properties" in node) {
                if (node.properties === null || typeof node.properties !== "object" || Array.isArray(node.properties)) fail(where, "properties must be an object");
                out.properties = {};
                for (const [k, v] of Object.entries(node.properties)) out.properties[k] = visit(v, `${where}/properties/${k}`, scope);
            }
            if ("required" in node && (!Array.isArray(node.required) || node.required.some((r) => typeof r !== "string"))) fail(where, "required must be an array of strings");
            if (node.additionalProperties !== undefined && typeof node.additionalProperties !== "boolean")
                out.additionalProperties = visit(node.additionalProperties, `${where}/additionalProperties`, scope);
        } else if (out.type === "array") {
            if (node.items === false) {
                // no items beyond prefixItems
                delete out.items;
                const n = Array.isArray(node.prefixItems) ? node.prefixItems.length : 0;
                out.maxItems = Math.min(out.maxItems ?? n, n);
            } else if ("items" in node) {
                if (Array.isArray(node.items)) fail(where, "items must be a schema (use prefixItems for tuples)");
                out.items = visit(node.items, `${where}/items`, scope);
            }
            if ("prefixItems" in node) {
                if (!Array.isArray(node.prefixItems)) fail(where, "prefixItems must be an array");
                out.prefixItems = node.prefixItems.map((v, i) => visit(v, `${where}/prefixItems/${i}`, scope));
            }
        }
        return out;
    };
    return visit(root, "", []);
}

// node-llama-cpp lets an "integer" have an exponent (1e5); llama-server's grammar does not.
const INTEGER_RULE_WITH_EXPONENT = 'integer-number-rule ::= "-"? ("0" | [1-9] [0-9]{0,15}) ([eE] [-+]? ("0" | [1-9] [0-9]{0,15}))?';
const INTEGER_RULE = 'integer-number-rule ::= "-"? ("0" | [1-9] [0-9]{0,15})';

function grammarForSchema(schema) {
    return cachedGrammar("schema:" + JSON.stringify(schema), async () => {
        let g;
        try {
            g = await llama.createGrammarForJsonSchema(normalizeSchema(schema));
        } catch (e) {
            if (e instanceof ApiError) throw e;
            throw badRequest(`invalid schema: ${e.message}`);
        }
        const text = g.grammar.split("\n").map((l) => l === INTEGER_RULE_WITH_EXPONENT ? INTEGER_RULE : l).join("\n");
        const rootLine = text.split("\n").find((l) => l.startsWith("root ::="));
        if (rootLine !== undefined && NEWLINE_TAIL.test(rootLine)) {
            const trimmed = text.replace(rootLine, rootLine.replace(NEWLINE_TAIL, ""));
            try {
                const grammar = await llama.createGrammar({grammar: trimmed});
                return {grammar, stopTriggers: [], trim: false};
            } catch {}
        }
        return {grammar: g, stopTriggers: ["\n\n\n\n"], trim: true}; // node-llama-cpp's own way
    });
}

function grammarForGbnf(gbnf) {
    return cachedGrammar("gbnf:" + gbnf, async () => {
        try {
            return {grammar: await llama.createGrammar({grammar: gbnf}), stopTriggers: [], trim: false};
        } catch (e) {
            throw badRequest(`invalid grammar: ${e.message}`);
        }
    });
}

function grammarForJsonObject() {
    return cachedGrammar("json", async () => {
        // llama.cpp's own json.gbnf (shipped by node-llama-cpp): root ::= object, finite whitespace.
        const g = await llama.getGrammarFor("json");
        return {grammar: await llama.createGrammar({grammar: g.grammar}), stopTriggers: [], trim: false};
    });
}

// ---------------------------------------------------------------- chat completions

const IMAGE_ERROR = "image input is not supported - hint: if this is unexpected, you may need to provide the mmproj";
const AUDIO_ERROR = "audio input is not supported - hint: if this is unexpected, you may need to provide the mmproj";

function messageText(msg, i) {
    if (msg === null || typeof msg !== "object" || Array.isArray(msg)) throw badRequest(`messages[${i}] must be an object`);
    if (typeof msg.role !== "string" || msg.role === "") throw badRequest(`messages[${i}].role must be a non-empty string`);
    const c = msg.content;
    if (typeof c === "string") return c;
    if (c === null || c === undefined) {
        if (msg.role === "assistant") return "";
        throw badRequest(`messages[${i}]: Expected 'content' to be a string or an array`);
    }
    if (!Array.isArray(c)) throw badRequest(`messages[${i}]: Expected 'content' to be a string or an array`);
    const texts = [];
    for (const [j, part] of c.entries()) {
        const type = part?.type;
        if (type === "text") {
            if (typeof part.text !== "string") throw badRequest(`messages[${i}].content[${j}].text must be a string`);
            texts.push(part.text);
        } else if (type === "image_url") {
            // llama-server without a projector throws std::runtime_error -> 500 server_error
            throw new ApiError(500, IMAGE_ERROR, "server_error");
        } else if (type === "input_audio") {
            throw new ApiError(500, AUDIO_ERROR, "server_error");
        } else {
            throw badRequest(`messages[${i}].content[${j}]: unsupported content part type '${type}'`);
        }
    }
    return texts.join("\n");
}

function chatmlPrompt(messages) {
    let s = "";
    for (const [i, m] of messages.entries()) s += `<|im_start|>${m.role}\n${messageText(m, i)}<|im_end|>\n`;
    return s + "<|im_start|>assistant\n";
}

function optNumber(body, key, def, {min = -Infinity, max = Infinity, integer = false} = {}) {
    const v = body[key];
    if (v === undefined || v === null) return def;
    if (typeof v !== "number" || !Number.isFinite(v) || (integer && !Number.isInteger(v)) || v < min || v > max)
        throw badRequest(`'${key}' must be ${integer ? "an integer" : "a number"}${min > -Infinity ? ` >= ${min}` : ""}${max < Infinity ? ` <= ${max}` : ""}`);
    return v;
}

async function parseChatRequest(bodyBuf) {
    let body;
    try {
        body = JSON.parse(bodyBuf.toString("utf8"));
    } catch (e) {
        throw badRequest(`invalid JSON in request body: ${e.message}`);
    }
    if (body === null || typeof body !== "object" || Array.isArray(body)) throw badRequest("the request body must be a JSON object");
    if (!Array.isArray(body.messages)) throw badRequest("Expected 'messages' to be an array");
    if (body.messages.length === 0) throw badRequest("'messages' must not be empty");
    if (body.stream === true) throw badRequest("streaming is not supported by this test engine (tools/llm-engine)");
    if (body.n !== undefined && body.n !== null && body.n !== 1) throw badRequest("Only one completion choice is allowed");

    const prompt = chatmlPrompt(body.messages); // may throw the image error (500)

    const maxTokensKey = body.max_completion_tokens !== undefined && body.max_completion_tokens !== null ? "max_completion_tokens" : "max_tokens";
    const maxTokens = optNumber(body, maxTokensKey, 512, {min: -1, integer: true}); // -1: until the context is full
    const temperature = optNumber(body, "temperature", 0.8, {min: 0});
    const topP = optNumber(body, "top_p", 0.95, {min: 0, max: 1});
    const topK = optNumber(body, "top_k", 40, {min: 0, integer: true});
    const minP = optNumber(body, "min_p", 0.05, {min: 0, max: 1});
    let seed = optNumber(body, "seed", -1, {integer: true});
    seed = seed < 0 ? undefined : seed % 4294967296;

    let stop = body.stop ?? [];
    if (typeof stop === "string") stop = [stop];
    if (!Array.isArray(stop) || stop.some((s) => typeof s !== "string")) throw badRequest("'stop' must be a string or an array of strings");
    stop = stop.filter((s) => s !== "");

    let grammarInfo = null;
    const rf = body.response_format;
    if (rf !== undefined && rf !== null) {
        if (typeof rf !== "object" || Array.isArray(rf)) throw badRequest("'response_format' must be an object");
        const type = rf.type ?? "";
        if (type === "json_schema") {
            const wrapper = rf.json_schema;
            const schema = wrapper?.schema;
            if (schema === null || typeof schema !== "object" || Array.isArray(schema))
                throw badRequest("invalid schema: response_format.json_schema.schema must be a JSON object");
            grammarInfo = await grammarForSchema(schema);
        } else if (type === "json_object") {
            grammarInfo = rf.schema && typeof rf.schema === "object" ? await grammarForSchema(rf.schema) : await grammarForJsonObject();
        } else if (type !== "text" && type !== "") {
            throw badRequest(`response_format type must be one of "text" or "json_object", but got: ${type}`);
        }
    }
    if (grammarInfo === null && body.json_schema && typeof body.json_schema === "object") grammarInfo = await grammarForSchema(body.json_schema);
    if (grammarInfo === null && typeof body.grammar === "string" && body.grammar.trim() !== "") grammarInfo = await grammarForGbnf(body.grammar);

    const tokens = model.tokenize(prompt, true);
    if (model.tokens.bos != null && model.tokens.shouldPrependBosToken) tokens.unshift(model.tokens.bos);
    if (tokens.length >= nCtx) {
        throw new ApiError(400, "the request exceeds the available context size, try increasing it", "exceed_context_size_error",
            {n_prompt_tokens: tokens.length, n_ctx: nCtx});
    }
    return {tokens, maxTokens, temperature, topP, topK, minP, seed, stop, grammarInfo};
}

function randomId() {
    const alphabet = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    const bytes = crypto.randomBytes(32);
    let s = "";
    for (const b of bytes) s += alphabet[b % alphabet.length];
    return s;
}

// Runs one completion on a free sequence. `isGone()` tells when the client hung up.
async function runCompletion(req, isGone) {
    const ticket = acquireSequence();
    const seq = await new Promise((resolve) => {
        let settled = false;
        const watch = setInterval(() => {
            if (!settled && isGone()) {
                settled = true;
                clearInterval(watch);
                ticket.cancel();
                resolve(null);
            }
        }, 50);
        ticket.promise.then((s) => {
            if (settled) { releaseSequence(s); return; } // handed over after the client left
            settled = true;
            clearInterval(watch);
            resolve(s);
        });
    });
    if (seq === null) return null;
    stats.in_flight++;
    stats.in_flight_max = Math.max(stats.in_flight_max, stats.in_flight);
    const tStart = performance.now();
    let tFirst = null;
    const out = [];
    let sampled = 0;
    let finish = "length";
    let text = null;
    try {
        await seq.clearHistory(); // no prefix reuse: every request is evaluated from scratch
        const room = nCtx - req.tokens.length;
        const limit = req.maxTokens < 0 ? room : Math.min(req.maxTokens, room);
        if (limit > 0) {
            const grammarEvaluationState = req.grammarInfo ? new LlamaGrammarEvaluationState({model, grammar: req.grammarInfo.grammar}) : undefined;
            const stopStrings = [...req.stop, ...(req.grammarInfo?.stopTriggers ?? [])];
            const window = stopStrings.length ? Math.max(...stopStrings.map((s) => s.length)) + 8 : 0;
            const it = seq.evaluate(req.tokens, {
                temperature: req.temperature, topP: req.topP, topK: req.topK, minP: req.minP, seed: req.seed,
                grammarEvaluationState, yieldEogToken: true,
            });
            for await (const token of it) {
                if (tFirst === null) tFirst = performance.now();
                sampled++;
                if (model.isEogToken(token)) { finish = "stop"; break; }
                out.push(token);
                if (window > 0) {
                    const tail = model.detokenize(out.slice(-window));
                    if (stopStrings.some((s) => tail.includes(s))) {
                        const full = model.detokenize(out);
                        let cut = full.length;
                        for (const s of stopStrings) { const k = full.indexOf(s); if (k >= 0 && k < cut) cut = k; }
                        text = full.slice(0, cut);
                        finish = "stop";
                        break;
                    }
                }
                if (sampled >= limit) { finish = "length"; break; }
                if (isGone()) break;
            }
        }
    } finally {
        stats.in_flight--;
        releaseSequence(seq);
    }
    if (isGone()) return null;
    if (text === null) text = model.detokenize(out);
    if (req.grammarInfo?.trim && finish === "stop") text = text.trimEnd();
    const tEnd = performance.now();
    const promptMs = (tFirst ?? tEnd) - tStart;
    const predictedMs = tFirst === null ? 0 : tEnd - tFirst;
    return {
        id: "chatcmpl-" + randomId(),
        object: "chat.completion",
        created: Math.floor(Date.now() / 1000),
        model: modelName,
        system_fingerprint: "llm-engine-node-llama-cpp-3.21.1",
        choices: [{index: 0, message: {role: "assistant", content: text}, finish_reason: finish}],
        usage: {
            prompt_tokens: req.tokens.length,
            completion_tokens: sampled, // like llama-server's n_decoded: counts a sampled end-of-generation token
            total_tokens: req.tokens.length + sampled,
            prompt_tokens_details: {cached_tokens: 0},
        },
        timings: {
            cache_n: 0,
            prompt_n: req.tokens.length,
            prompt_ms: round3(promptMs),
            predicted_n: sampled,
            predicted_ms: round3(predictedMs),
            predicted_per_second: predictedMs > 0 ? round3(sampled / (predictedMs / 1000)) : 0,
        },
    };
}
const round3 = (x) => Math.round(x * 1000) / 1000;

// ---------------------------------------------------------------- HTTP/1.1 on net

const REQUEST_URI_MAX_LENGTH = 8192;  // CPPHTTPLIB_REQUEST_URI_MAX_LENGTH: longer request line -> 414
const HEADER_MAX_LENGTH = 8192;       // CPPHTTPLIB_HEADER_MAX_LENGTH
const HEADER_MAX_COUNT = 100;         // CPPHTTPLIB_HEADER_MAX_COUNT
const MAX_LINE_LENGTH = 1 << 20;      // a line this long without LF: give up on the connection
const PAYLOAD_MAX_LENGTH = 100 * 1024 * 1024;
const UNREAD_PAYLOAD_MAX_LENGTH = 256 * 1024; // for --drain-unread-body
const READ_TIMEOUT_MS = 600 * 1000;   // llama-server's --timeout (read) default
const METHODS = new Set(["GET", "HEAD", "POST", "PUT", "DELETE", "CONNECT", "OPTIONS", "TRACE", "PATCH", "PRI"]);
const TOKEN_RE = /^[!#$%&'*+\-.^_`|~0-9A-Za-z]+$/;
const REASONS = {
    100: "Continue", 200: "OK", 204: "No Content", 400: "Bad Request", 401: "Unauthorized", 404: "Not Found",
    405: "Method Not Allowed", 413: "Payload Too Large", 414: "URI Too Long", 500: "Internal Server Error",
    501: "Not Implemented", 503: "Service Unavailable",
};
const PUBLIC_PATHS = new Set(["/health", "/v1/health", "/models", "/v1/models", "/api/tags"]);
const LOADING_ERROR = new ApiError(503, "Loading model", "unavailable_error");
const AUTH_ERROR = new ApiError(401, "Invalid API Key", "authentication_error");

let loadingUntil = Infinity; // set when ready

class Connection {
    constructor(sock) {
        this.sock = sock;
        this.id = stats.connections;
        this.buf = Buffer.alloc(0);
        this.eof = false;
        this.gone = false;
        this.waiter = null;
        this.served = 0;
        this.afterEarlyError = false;
        sock.setNoDelay(true);
        sock.on("data", (d) => {
            this.buf = this.buf.length === 0 ? d : Buffer.concat([this.buf, d]);
            this.wake();
        });
        sock.on("end", () => { this.eof = true; this.wake(); });
        sock.on("close", () => { this.eof = true; this.gone = true; this.wake(); });
        sock.on("error", () => {});
        this.loop().catch((e) => {
            process.stderr.write(`${PROG}: connection ${this.id}: internal error: ${e.stack ?? e}\n`);
            this.sock.destroy();
        });
    }

    wake() {
        const w = this.waiter;
        this.waiter = null;
        if (w) w();
    }

    // Waits until bytes arrive, the peer ends, or timeoutMs passes; true on timeout.
    async more(timeoutMs) {
        if (this.eof) return false;
        let timer = null;
        let timedOut = false;
        await new Promise((resolve) => {
            this.waiter = resolve;
            if (timeoutMs > 0 && Number.isFinite(timeoutMs)) timer = setTimeout(() => { timedOut = true; this.wake(); }, timeoutMs);
        });
        if (timer) clearTimeout(timer);
        return timedOut;
    }

    // One line including its LF (cpp-httplib's stream_line_reader::getline), or the bytes up
    // to EOF when the peer ended without LF; null when nothing could be read (EOF, timeout).
    // `idle`: waiting for a new request, so the keep-alive timeout applies.
    async readLine(idle) {
        for (;;) {
            const nl = this.buf.indexOf(0x0a);
            if (nl >= 0) {
                const line = this.buf.subarray(0, nl + 1);
                this.buf = this.buf.subarray(nl + 1);
                return line;
            }
            if (this.buf.length > MAX_LINE_LENGTH) return null;
            if (this.eof) {
                if (this.buf.length === 0) return null;
                const line = this.buf;
                this.buf = Buffer.alloc(0);
                return line;
            }
            const timeout = idle && this.buf.length === 0 ? opts.keepAliveTimeout * 1000 : READ_TIMEOUT_MS;
            if (await this.more(timeout)) return null;
        }
    }

    async readBytes(n) {
        while (this.buf.length < n) {
            if (this.eof) return null;
            if (await this.more(READ_TIMEOUT_MS)) return null;
        }
        const out = this.buf.subarray(0, n);
        this.buf = this.buf.subarray(n);
        return out;
    }

    // cpp-httplib's read_headers: null on EOF, false when malformed, else a Map (lower-case keys).
    async readHeaders() {
        const headers = new Map();
        let count = 0;
        for (;;) {
            const line = await this.readLine(false);
            if (line === null) return null;
            const s = line.toString("latin1");
            if (!s.endsWith("\r\n")) {
                if (line[line.length - 1] !== 0x0a) return null; // EOF in the middle of a line
                continue; // cpp-httplib skips a line that does not end in CRLF
            }
            if (s.length === 2) return headers;
            if (s.length > HEADER_MAX_LENGTH) return false;
            if (++count > HEADER_MAX_COUNT) return false;
            const colon = s.indexOf(":");
            if (colon <= 0) return false;
            const key = s.slice(0, colon);
            if (!TOKEN_RE.test(key)) return false;
            const value = s.slice(colon + 1, s.length - 2).replace(/^[ \t]+|[ \t]+$/g, "");
            const k = key.toLowerCase();
            if (!headers.has(k)) headers.set(k, Buffer.from(value, "latin1").toString("utf8"));
        }
    }

    async readChunked() {
        const parts = [];
        let total = 0;
        for (;;) {
            const line = await this.readLine(false);
            if (line === null) return null;
            const m = /^([0-9a-fA-F]+)[ \t]*(;[^\r\n]*)?\r?\n$/.exec(line.toString("latin1"));
            if (!m) return false;
            const size = parseInt(m[1], 16);
            if (size === 0) break;
            total += size;
            if (total > PAYLOAD_MAX_LENGTH) return false;
            const data = await this.readBytes(size + 2);
            if (data === null) return null;
            parts.push(data.subarray(0, size));
        }
        for (;;) { // trailers
            const line = await this.readLine(false);
            if (line === null) return null;
            if (line.length <= 2) break;
        }
        return Buffer.concat(parts);
    }

    write(status, body, {close = false, contentType = "application/json; charset=utf-8", extraHeaders = []} = {}) {
        if (this.gone) return;
        const payload = body === null ? Buffer.alloc(0) : Buffer.from(typeof body === "string" ? body : JSON.stringify(body), "utf8");
        let head = `HTTP/1.1 ${status} ${REASONS[status] ?? "Unknown"}\r\n`;
        if (payload.length > 0) head += `Content-Type: ${contentType}\r\n`;
        head += `Content-Length: ${payload.length}\r\n`;
        head += close ? "Connection: close\r\n" : `Keep-Alive: timeout=${opts.keepAliveTimeout}, max=${opts.keepAliveMax}\r\n`;
        head += "Server: llama.cpp\r\n";
        for (const h of extraHeaders) head += h + "\r\n";
        head += "\r\n";
        this.sock.write(payload.length ? Buffer.concat([Buffer.from(head, "latin1"), payload]) : Buffer.from(head, "latin1"));
        if (status >= 500) stats.errors_5xx++;
        else if (status >= 400) stats.errors_4xx++;
    }

    writeError(err, close) {
        this.write(err.code, err.body(), {close});
    }

    async loop() {
        for (;;) {
            const line = await this.readLine(true);
            if (line === null) break;
            this.served++;
            stats.http_requests++;
            if (this.afterEarlyError) stats.requests_after_early_error++;
            const last = this.served >= opts.keepAliveMax;

            if (line.length > REQUEST_URI_MAX_LENGTH) {
                // cpp-httplib: reads (and drops) the following header block, answers 414 with no body
                const h = await this.readHeaders();
                stats.bad_requests++;
                log(`conn ${this.id}: request line of ${line.length} bytes -> 414`);
                this.write(414, null, {close: last || h === null});
                if (last || h === null) break;
                continue;
            }
            const reqLine = parseRequestLine(line);
            if (reqLine === null) {
                stats.bad_requests++;
                log(`conn ${this.id}: malformed request line ${JSON.stringify(line.toString("latin1").slice(0, 60))} -> 400`);
                this.write(400, null, {close: last});
                if (last) break;
                continue;
            }
            const headers = await this.readHeaders();
            if (headers === null || headers === false) {
                stats.bad_requests++;
                log(`conn ${this.id}: malformed headers -> 400`);
                this.write(400, null, {close: last || headers === null});
                if (last || headers === null) break;
                continue;
            }
            const connHeader = (headers.get("connection") ?? "").toLowerCase();
            const close = last || connHeader === "close" || (reqLine.version === "HTTP/1.0" && connHeader !== "keep-alive");
            const keepGoing = await this.handle(reqLine, headers, close);
            if (!keepGoing || close || this.gone) break;
        }
        this.finish();
    }

    finish() {
        if (this.gone) return;
        this.sock.end();
        setTimeout(() => this.sock.destroy(), 1000).unref();
    }

    // Skips an unread body like newer cpp-httplib versions do (only with --drain-unread-body).
    async drainBody(headers) {
        if (!opts.drainUnreadBody) return true;
        const te = (headers.get("transfer-encoding") ?? "").toLowerCase();
        if (te.includes("chunked")) {
            const b = await this.readChunked();
            return b !== null && b !== false && b.length <= UNREAD_PAYLOAD_MAX_LENGTH;
        }
        const n = Number(headers.get("content-length") ?? "0");
        if (!Number.isSafeInteger(n) || n < 0 || n > UNREAD_PAYLOAD_MAX_LENGTH) return false;
        return (await this.readBytes(n)) !== null;
    }

    // Returns false when the connection must be closed.
    async handle(reqLine, headers, close) {
        const {method, target} = reqLine;
        const qm = target.indexOf("?");
        const pathname = qm >= 0 ? target.slice(0, qm) : target;
        const isChat = method === "POST" && (pathname === "/v1/chat/completions" || pathname === "/chat/completions");
        if (isChat) stats.requests++;
        log(`conn ${this.id}: ${method} ${target}`);

        // cpp-httplib answers Expect: 100-continue before routing
        if ((headers.get("expect") ?? "").toLowerCase() === "100-continue") this.sock.write("HTTP/1.1 100 Continue\r\n\r\n");

        // ---- pre-routing (llama-server's middlewares): the body is NOT read here
        if (method === "OPTIONS") {
            this.write(200, null, {close, extraHeaders: [
                "Access-Control-Allow-Credentials: true", "Access-Control-Allow-Methods: GET, POST", "Access-Control-Allow-Headers: *",
            ]});
            return (await this.drainBody(headers)) || false;
        }
        if (pathname !== "/stats") {
            let early = null;
            if (performance.now() < loadingUntil) early = LOADING_ERROR;
            else if (opts.apiKey !== null && !PUBLIC_PATHS.has(pathname)) {
                let key = headers.get("authorization") ?? "";
                if (key === "") key = headers.get("x-api-key") ?? "";
                if (key.startsWith("Bearer ")) key = key.slice(7);
                if (key !== opts.apiKey) early = AUTH_ERROR;
            }
            if (early !== null) {
                stats.early_errors++;
                this.afterEarlyError = true;
                log(`conn ${this.id}: early ${early.code} (body left unread)`);
                this.writeError(early, close);
                return (await this.drainBody(headers)) || false;
            }
        }

        // ---- read the body
        let body = Buffer.alloc(0);
        const te = (headers.get("transfer-encoding") ?? "").toLowerCase();
        if (te !== "") {
            if (te !== "chunked") {
                this.write(400, null, {close: true});
                return false;
            }
            const b = await this.readChunked();
            if (b === null) return false;
            if (b === false) {
                this.write(400, null, {close: true});
                return false;
            }
            body = b;
        } else if (headers.has("content-length")) {
            const cl = headers.get("content-length");
            if (!/^\d+$/.test(cl)) {
                this.write(400, null, {close: true});
                return false;
            }
            const n = Number(cl);
            if (n > PAYLOAD_MAX_LENGTH) {
                this.write(413, null, {close: true});
                return false;
            }
            const b = await this.readBytes(n);
            if (b === null) return false;
            body = b;
        }

        // ---- routing
        if (method === "GET" && (pathname === "/health" || pathname === "/v1/health")) {
            this.write(200, {status: "ok"}, {close});
        } else if (method === "GET" && (pathname === "/v1/models" || pathname === "/models")) {
            this.write(200, modelsBody(), {close});
        } else if (method === "GET" && pathname === "/stats") {
            this.write(200, stats, {close});
        } else if (isChat) {
            await this.chat(body, close);
        } else {
            this.writeError(new ApiError(404, "File Not Found", "not_found_error"), close);
        }
        return true;
    }

    async chat(body, close) {
        let result;
        try {
            const req = await parseChatRequest(body);
            // like llama-server, a peer that closed (FIN) while we work has gone: drop the task
            result = await runCompletion(req, () => this.eof);
        } catch (e) {
            if (e instanceof ApiError) {
                log(`conn ${this.id}: ${e.code} ${e.message}`);
                this.writeError(e, close);
                return;
            }
            process.stderr.write(`${PROG}: completion failed: ${e.stack ?? e}\n`);
            this.writeError(new ApiError(500, String(e.message ?? e), "server_error"), close);
            return;
        }
        if (result === null) {
            stats.client_disconnects++;
            log(`conn ${this.id}: client went away, completion dropped`);
            return;
        }
        stats.completions++;
        this.write(200, result, {close});
    }
}

function parseRequestLine(buf) {
    // cpp-httplib's parse_request_line: CRLF required, exactly three space-separated parts,
    // a known method and HTTP/1.0 or HTTP/1.1
    let s = buf.toString("latin1");
    const nul = s.indexOf("\0");
    if (nul >= 0) s = s.slice(0, nul);
    if (s.length < 2 || !s.endsWith("\r\n")) return null;
    const parts = s.slice(0, -2).split(" ").filter((p) => p !== "");
    if (parts.length !== 3) return null;
    const [method, target, version] = parts;
    if (!METHODS.has(method)) return null;
    if (version !== "HTTP/1.1" && version !== "HTTP/1.0") return null;
    return {method, target, version};
}

function modelsBody() {
    return {
        object: "list",
        data: [{
            id: modelName,
            object: "model",
            created: startedAt,
            owned_by: "llamacpp",
            meta: {
                vocab_type: 1,
                n_vocab: model.fileInfo?.metadata?.tokenizer?.ggml?.tokens?.length ?? null,
                n_ctx_train: model.trainContextSize,
                n_embd: model.embeddingVectorSize ?? null,
                n_params: model.fileInsights?.totalParameters ?? null,
                size: model.size ?? modelFileSize,
                n_ctx: nCtx,
                n_parallel: opts.sequences,
            },
        }],
    };
}

// ---------------------------------------------------------------- listen

const startedAt = Math.floor(Date.now() / 1000);
const server = net.createServer({allowHalfOpen: true}, (sock) => {
    stats.connections++;
    new Connection(sock);
});
server.on("error", (e) => fail(`cannot listen on ${opts.host}:${opts.port}: ${e.message}`));
server.listen({host: opts.host, port: opts.port, backlog: 128}, () => {
    const {port} = server.address();
    loadingUntil = performance.now() + opts.loadingSeconds * 1000;
    const hostForUrl = opts.host.includes(":") ? `[${opts.host}]` : opts.host;
    log(`model ${modelName} loaded in ${Math.round(loadMs)} ms; ${opts.sequences} sequences x ${nCtx} tokens, ${opts.threads} thread(s)`);
    ready = true;
    process.stdout.write(`OPENAI_BASE_URL=http://${hostForUrl}:${port}/v1\n`);
});
