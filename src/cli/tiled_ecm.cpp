// The tiled_ecm binary: the whole command line is src/cli/main.cpp's.
#include "tiled_ecm/src/cli/commands.h"

int main(int argc, char** argv) { return tecm::cli::run_main(argc, argv, nullptr); }
