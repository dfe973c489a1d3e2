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
crowd_warnings(crowd_llm)
