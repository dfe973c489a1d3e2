find_package(CURL REQUIRED)
# SHA-256 and base64 (llm/digest.cpp).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

add_library(crowd_llm STATIC
  digest.cpp
  untrusted.cpp
  config.cpp
  protocol.cpp
  transport.cpp
  probe.cpp
  llm_brain.cpp
)
target_include_directories(crowd_llm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(crowd_llm PUBLIC crowd_sim nlohmann_json::nlohmann_json PRIVATE CURL::libcurl OpenSSL::Crypto Threads::Threads)
# Where the prompt templates are read from by default (users edit them there, or pass --prompts DIR).
target_compile_definitions(crowd_llm PUBLIC CROWD_PROMPT_DIR="${PROJECT_SOURCE_DIR}/prompts")
crowd_warnings(crowd_llm)
