// Where the shared third-party models are (../shared/models beside the clone); tests skip without them.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

inline std::string modelPath(const std::string& rel) {
    return std::string(IMPOSTOR_MODELS_DIR) + "/" + rel;
}

#define REQUIRE_MODELS()                                                                             \
    do {                                                                                             \
        if (!std::filesystem::is_directory(IMPOSTOR_MODELS_DIR))                                     \
            GTEST_SKIP() << "shared models not found at " IMPOSTOR_MODELS_DIR " (../shared/models)"; \
    } while (0)
