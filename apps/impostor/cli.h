// The `impostor` command line as a function, so tests run it in-process (the executable's main calls it).
#pragma once

namespace impostor {

// Parses argv, runs the subcommand, prints errors as `impostor: error: FILE: reason`; the exit status.
int run(int argc, char** argv);

}  // namespace impostor
