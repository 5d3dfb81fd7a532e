// track.csv as the workstation reads it back.
#include "app/track_csv.h"
#include "fuzz_support.h"

LT_FUZZ_READER({ lt::read_track_csv(lt::fuzz::write_input(data, size, ".csv")); })
