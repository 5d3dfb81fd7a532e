// One reading of a CSV line for every CSV we read (track.csv, groundtruth.csv, trajectory3d.csv,
// a breathing trace): cells split at commas (no quoting: none of our files quote), each cell
// without the spaces, tabs and carriage return around it. "a,,b," is four cells, the last empty.
#pragma once
#include <string>
#include <vector>

namespace lt {

std::vector<std::string> split_csv_line(const std::string& line);

}  // namespace lt
