// Text from servers and users made safe (llm/untrusted.h): UTF-8 repair and cutting,
// nesting limits, credential redaction.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include "llm/untrusted.h"

using namespace crowd;

TEST_SUITE("llm_untrusted") {

TEST_CASE("ill-formed UTF-8 is replaced, one U+FFFD per maximal subpart; well-formed text is kept") {
    const std::string r = "\xEF\xBF\xBD";
    CHECK(llm::utf8Valid("plain ascii"));
    CHECK(llm::utf8Valid("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80"));
    CHECK(llm::utf8Sanitize("caf\xC3\xA9") == "caf\xC3\xA9");
    // A model's output cut inside a character, at the end and in the middle.
    CHECK(llm::utf8Sanitize("ab\xE2\x82") == "ab" + r);
    CHECK(llm::utf8Sanitize("a\xE2\x82z") == "a" + r + "z");
    // Latin-1 bytes of a gateway's error page: each byte its own subpart.
    CHECK(llm::utf8Sanitize("Fehler: Zugriff verweigert \xFC\xE4") == "Fehler: Zugriff verweigert " + r + r);
    // Overlong forms, surrogates and code points past U+10FFFF are ill-formed too.
    CHECK(llm::utf8Sanitize("\xC0\xAF") == r + r);
    CHECK(llm::utf8Sanitize("\xED\xA0\x80") == r + r + r);
    CHECK(llm::utf8Sanitize("\xF4\x90\x80\x80") == r + r + r + r);
    CHECK(llm::utf8Sanitize("\xF0\x9F\x98") == r);
    for (int b = 0; b < 256; ++b) CHECK(llm::utf8Valid(llm::utf8Sanitize(std::string(1, char(b)) + "x\x80\xFF")));
    // What comes out goes into JSON without an exception.
    CHECK_NOTHROW((void)nlohmann::json(llm::utf8Sanitize("\xFF\xFE bad")).dump());
}

TEST_CASE("text is cut at a character boundary, never inside one") {
    const std::string euro = "\xE2\x82\xAC";
    const std::string s = euro + euro + euro; // 9 bytes
    CHECK(llm::utf8Cut(s, 9) == s);
    CHECK(llm::utf8Cut(s, 8) == euro + euro + "...");
    CHECK(llm::utf8Cut(s, 7) == euro + euro + "...");
    CHECK(llm::utf8Cut(s, 6) == euro + euro + "...");
    CHECK(llm::utf8Cut(s, 5) == euro + "...");
    for (size_t n = 0; n < s.size(); ++n) CHECK(llm::utf8Valid(llm::utf8Cut(s, n)));
}

TEST_CASE("deep nesting is refused before the parser recurses") {
    CHECK(llm::jsonNestingWithin("[[[]]]", 3));
    CHECK_FALSE(llm::jsonNestingWithin("[[[[]]]]", 3));
    CHECK(llm::jsonNestingWithin(R"({"a":"[[[[[[[[[[[["})", 1)); // brackets in a string do not count
    CHECK(llm::jsonNestingWithin(R"({"a":"\"[[[[","b":1})", 1));
    const std::string deep = std::string(1000000, '[') + std::string(1000000, ']');
    CHECK(llm::parseUntrusted(deep).is_discarded());
    CHECK(llm::parseUntrusted(std::string(64, '[') + std::string(64, ']')).is_array());
    CHECK(llm::parseUntrusted("{\"t\":\"caf\xC3\"}")["t"] == "caf\xEF\xBF\xBD");
    // Numbers a grammar allows but a double cannot hold: the largest finite, sign kept.
    const auto huge = llm::parseUntrusted(R"({"a":4E687249426,"b":-9e999,"c":"1e999","d":[1.5e3,-0.25],"e":1e-999})");
    REQUIRE(huge.is_object());
    CHECK(huge["a"] == 1e308);
    CHECK(huge["b"] == -1e308);
    CHECK(huge["c"] == "1e999");
    CHECK(huge["d"][0] == 1500.0);
    CHECK(huge["e"] == 0.0);
}

TEST_CASE("credentials anywhere in a URL are redacted") {
    CHECK(llm::redactUrl("http://127.0.0.1:8080/v1") == "http://127.0.0.1:8080/v1");
    CHECK(llm::redactUrl("https://user:sk-secret@api.example.com/v1") == "https://[redacted]@api.example.com/v1");
    CHECK(llm::redactUrl("https://x.openai.azure.com/openai?api-key=abc123&api-version=2024") ==
          "https://x.openai.azure.com/openai?api-key=[redacted]&api-version=[redacted]");
    CHECK(llm::redactUrl("http://h/v1#token") == "http://h/v1#[redacted]");
    CHECK(llm::urlHost("https://k:s@API.OpenAI.com:443/v1?x=1") == "api.openai.com");
    CHECK(llm::urlHost("http://[::1]:8080/v1") == "[::1]");
    CHECK(llm::urlHost("http://127.0.0.1/v1") == "127.0.0.1");
    const auto secrets = llm::urlSecrets("https://user:sk-secret@h/v1?api-key=abc123");
    std::string text = "curl said: cannot reach https://user:sk-secret@h/v1?api-key=abc123 (sk-secret)";
    llm::scrubSecrets(text, secrets);
    CHECK(text.find("sk-secret") == std::string::npos);
    CHECK(text.find("abc123") == std::string::npos);
}

} // TEST_SUITE
