// The command-line help: one text for `lungtrack help`, the usage on a bad call, the man page
// (`lungtrack help --man`, installed as lungtrack(1)) and the README's command list (a test
// keeps the README's block equal to command_list()).
#pragma once
#include <string>

namespace lt {

// The README's "The command line" block, one entry per command.
const std::string& command_list();
// `lungtrack help COMMAND`: the command's entry and what its options do; empty when unknown.
std::string command_help(const std::string& command);
// lungtrack(1) in troff (man) format, from the same text.
std::string man_page();

}  // namespace lt
