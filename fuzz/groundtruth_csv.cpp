// groundtruth.csv.
#include "fuzz_support.h"
#include "io/groundtruth.h"

LT_FUZZ_READER({ lt::read_groundtruth_csv(lt::fuzz::write_input(data, size, ".csv")); })
