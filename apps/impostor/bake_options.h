// The bake options `impostor bake` and `impostor batch` share (a batch's defaults for every asset), registered
// from the library's option table (libbake/bake_options.h): one row there is one option here.
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <set>
#include <string>

#include "libbake/bake_job.h"

namespace impostor {

struct BakeOptions {
    std::string input;
    std::string output;
    int threads = 0;
    // Checks and applies the options given, in the table's order, to a default job (libbake::Error Usage);
    // call after parsing.
    void resolve();
    // The job these options describe (after resolve()).
    libbake::BakeJob job() const {
        libbake::BakeJob j = job_;
        j.input = input;
        j.output = output;
        return j;
    }
    // Whether the command line gave the option named `name` ("resolution", "depth-format").
    bool given(const std::string& name) const;
    std::set<std::string> givenNames() const;

    std::map<std::string, std::string> text;  // by row name: what the command line said
    std::map<std::string, bool> flags;        // by row name: flags present
    std::map<std::string, CLI::Option*> registered;

  private:
    libbake::BakeJob job_;
};

// Registers every row of the option table (not the input, the output or --threads) on `cmd`.
void addSettingOptions(CLI::App& cmd, BakeOptions& o);

}  // namespace impostor
