// uavrhc: the command-line program (app/cli.cpp).
#include "app/cli.h"

int main(int argc, char** argv) { return uavrhc::app::cli_main(argc, argv); }
