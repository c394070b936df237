// impostor: bake True Impostors atlases from meshes, and inspect them.
// Exit statuses: 0 success, 1 a check failed, 2 usage, 3-12 see libbake/error.h and README.md.
#include "cli.h"

int main(int argc, char** argv) {
    return impostor::run(argc, argv);
}
