// annotations.json (the physicist's marks), for a series of 1000 projections.
#include "app/annotations.h"
#include "fuzz_support.h"

LT_FUZZ_READER({ lt::Annotations::load(lt::fuzz::write_input(data, size, ".json"), 1000); })
