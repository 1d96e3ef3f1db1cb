// roboplace: where to place collaborating robot arms around a patient. See README.md.
#include <unistd.h>

#include <iostream>

#include "cli.h"

int main(int argc, char** argv) {
  const roboplace::app::Io io{&std::cout, &std::cerr, isatty(STDERR_FILENO) != 0};
  return roboplace::app::RunCli(argc, argv, io);
}
