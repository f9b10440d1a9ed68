// metricsfm: photos or video of a room to a metric 3D model.
#include "metricsfm/cli.hpp"

int main(int argc, char** argv) { return metricsfm::cli::Main(argc, argv); }
