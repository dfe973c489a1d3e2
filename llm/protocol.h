// What the LLM brain says to a model and how it reads the answer (DESIGN §7): prompt
// templates from versioned files, chat-completion bodies with a JSON Schema built per
// request from the scene, and the check of every answer against that schema and the scene.
// Pure functions of their inputs, so the live brain and replay build identical requests.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "llm/config.h"
#include "sim/minds/mind.h"

namespace crowd::sim {
struct Image;
}

namespace crowd::llm {

/// One prompt template: the system and user message texts with {{placeholders}}.
struct Template {
    std::string file;   ///< Where it was read from (error messages).
    std::string system; ///< May be empty.
    std::string user;
};

/// The three templates of a prompt folder.
struct Templates {
    Template dialog;   ///< dialog.v2.txt
    Template movement; ///< movement.v2.txt
    Template repair;   ///< repair.v2.txt (user part only)
};

/// Reads dialog.v2.txt, movement.v2.txt and repair.v2.txt from `dir`. Returns false with
/// `error` naming the file and the problem (missing file, no [user] section, unknown
/// placeholder) when a template is unusable.
bool loadTemplates(const std::string& dir, Templates& out, std::string* error);

/// A chat-completion request ready to send, and what its answer is checked against.
struct BuiltRequest {
    enum Kind { Dialog, Movement } kind = Dialog;
    nlohmann::ordered_json body;     ///< The request body as sent (images inline).
    std::string text;                ///< body.dump(): the bytes sent.
    std::string hash;                ///< SHA-256 of text.
    nlohmann::ordered_json schema;   ///< The answer's JSON Schema.
    std::shared_ptr<const sim::Image> image; ///< The view sent, or null.
    std::string imageHash;           ///< SHA-256 of the image's PNG, empty without one.
    std::vector<int> agents;         ///< Agent indices the request is about (members or self).
    // Scene names the answer may use, resolved to indices.
    std::map<std::string, int> goals;   ///< Movement: "keep", "none" and location names.
    std::map<long long, int> ids;       ///< Speaker ids (dialog) or cohesion ids (movement) → agent index.
    std::map<std::string, int> facts;   ///< Dialog: fact keys the members know → fact index.
    int maxTokens = 0;                  ///< Completion tokens asked for (max_tokens).
    int trimmedEvents = 0;              ///< Memory events left out to fit the model's context.
    int promptTokensEstimate = 0;       ///< The prompt's size as estimated for the context check [tokens].
};

/// `schema` as sent in `dialect`: OpenAI's strict mode refuses minimum, maximum, maxLength
/// and maxItems, so they are left out (the answer checker still applies them).
nlohmann::ordered_json schemaForDialect(const nlohmann::ordered_json& schema, SchemaDialect dialect);
/// Completion tokens an answer to `schema` can need: the longest conforming answer at two
/// bytes a token, plus a margin. [Limit: <= 32768]
int tokenBudget(const nlohmann::ordered_json& schema);

/// Builds the dialog request of a group.
BuiltRequest buildDialog(const LlmConfig& config, const Templates& t, const sim::Scenario& sc,
                         const sim::DialogRequest& r);
/// Builds the movement request of an agent; the image goes along when config.vision is on.
BuiltRequest buildMovement(const LlmConfig& config, const Templates& t, const sim::Scenario& sc,
                           const sim::MovementRequest& r);
/// The request asking again after `content` was rejected with `error`.
BuiltRequest buildRepair(const Templates& t, const BuiltRequest& original, const std::string& content,
                         const std::string& error);

/// The request body as recorded: every image data URL replaced by "image:<sha256>".
nlohmann::ordered_json recordedBody(const BuiltRequest& r);

/// The outcome of checking one answer.
struct Checked {
    bool ok = false;
    std::string kind;   ///< Failure kind: empty_content, malformed_json, schema, unknown_name.
    std::string error;  ///< What was wrong, naming the field.
    int clamped = 0;    ///< Values mended to fit the schema (numbers clamped, texts cut, lists shortened).
    sim::DialogResult dialog;
    sim::MovementResult movement;
};

/// Checks the message content of an answer against the request's schema and scene and
/// converts it. <think>...</think> blocks are ignored, and a code fence around the JSON is
/// tolerated (json_object servers add one). Out-of-range values are mended, not refused.
Checked checkAnswer(const BuiltRequest& r, const std::string& content);

} // namespace crowd::llm
