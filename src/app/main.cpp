#include "app/cli.h"

int main(int argc, char** argv) {
  return floc::floc_main(argc, argv);
}
