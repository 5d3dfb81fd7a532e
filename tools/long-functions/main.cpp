// lungtrack-long-functions [--max-lines N] [--min-functions M] [--exempt PATH]... PATH...
// Lists every function (free, member, or a lambda at namespace scope) longer than N lines
// (default 80, counted from the first line of its signature to its closing brace) in the .h/.cpp
// files under each PATH; an exempt one (its file's path ends with an --exempt PATH) is listed
// but does not fail. Exit status 1 when one that is not exempt is too long, or when fewer than
// M functions were found at all (the scan lost its way: no vacuous pass); 2 on bad usage.
//
// A brace-counting scan, not a parser: enough for this project's style (clang-format'ed C++,
// no braces in macros). Comments, string and character literals (raw strings too) are blanked
// first; then, outside function bodies, each `{` is a namespace/class body (scanned further),
// a function body (when the text since the last `;`, `{` or `}` has a parenthesis), or an
// initialiser (skipped). A constructor's member initialised with braces (`x_{...}`) stays part
// of the signature.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct Function {
    std::string file, name;
    int first_line = 0, lines = 0;
};

// The source with comments and literals replaced by spaces (newlines kept, so lines still count).
std::string blank_comments_and_literals(const std::string& s) {
    std::string out = s;
    auto blank = [&](std::size_t from, std::size_t to) {
        for (std::size_t i = from; i < to && i < out.size(); ++i)
            if (out[i] != '\n') out[i] = ' ';
    };
    std::size_t i = 0;
    const std::size_t n = s.size();
    while (i < n) {
        const char c = s[i];
        if (c == '/' && i + 1 < n && s[i + 1] == '/') {
            const std::size_t end = s.find('\n', i);
            blank(i, end == std::string::npos ? n : end);
            i = end == std::string::npos ? n : end;
        } else if (c == '/' && i + 1 < n && s[i + 1] == '*') {
            const std::size_t end = s.find("*/", i + 2);
            const std::size_t stop = end == std::string::npos ? n : end + 2;
            blank(i, stop);
            i = stop;
        } else if (c == 'R' && i + 1 < n && s[i + 1] == '"' && (i == 0 || !(std::isalnum((unsigned char)s[i - 1]) || s[i - 1] == '_'))) {
            const std::size_t open = s.find('(', i + 2);
            if (open == std::string::npos) break;
            const std::string close = ")" + s.substr(i + 2, open - i - 2) + "\"";
            const std::size_t end = s.find(close, open);
            const std::size_t stop = end == std::string::npos ? n : end + close.size();
            blank(i, stop);
            i = stop;
        } else if (c == '"' || (c == '\'' && !(i > 0 && std::isxdigit((unsigned char)s[i - 1])))) {
            // A quote after a hex digit is a digit separator (1'000), not a character literal.
            std::size_t j = i + 1;
            while (j < n && s[j] != c && s[j] != '\n') j += s[j] == '\\' ? 2 : 1;
            blank(i, std::min(j + 1, n));
            i = j + 1;
        } else if (c == '#' && (i == 0 || s[i - 1] == '\n' || s.find_last_not_of(" \t", i - 1) == s.rfind('\n', i - 1))) {
            std::size_t j = i;  // a preprocessor line, with its continuations
            while (j < n && !(s[j] == '\n' && s[j - 1] != '\\')) ++j;
            blank(i, j);
            i = j;
        } else {
            ++i;
        }
    }
    return out;
}

std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(" \t\n");
    if (a == std::string::npos) return "";
    return s.substr(a, s.find_last_not_of(" \t\n") - a + 1);
}

// The name a function head declares: the (qualified) identifier before its parameter list, or
// the variable a lambda initialises.
std::string function_name(const std::string& head) {
    static const std::regex lambda(R"(([A-Za-z_]\w*)\s*=\s*\[)");
    static const std::regex named(R"(((?:[A-Za-z_~][\w:~]*)|operator\s*[^\s(]+(?:\(\))?)\s*\()");
    std::smatch m;
    const std::size_t bracket = head.find('[');
    const std::size_t paren = head.find('(');
    if (bracket != std::string::npos && bracket < paren && std::regex_search(head, m, lambda)) return m[1].str() + " (lambda)";
    if (std::regex_search(head, m, named)) return m[1].str();
    return trim(head).substr(0, 40);
}

// True when the head is a constructor's signature with its member-initialiser list begun: a
// `:` (not `::`) after the parameter list's closing parenthesis.
bool in_member_initialisers(const std::string& head) {
    int depth = 0;
    bool params_closed = false;
    for (std::size_t i = 0; i < head.size(); ++i) {
        const char c = head[i];
        if (c == '(') ++depth;
        else if (c == ')' && --depth == 0) params_closed = true;
        else if (c == ':' && depth == 0 && params_closed) {
            const bool scope_op = (i + 1 < head.size() && head[i + 1] == ':') || (i > 0 && head[i - 1] == ':');
            if (!scope_op) return true;
        }
    }
    return false;
}

std::vector<Function> functions_in(const fs::path& path, const std::string& shown) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream buf;
    buf << in.rdbuf();
    const std::string src = blank_comments_and_literals(buf.str());

    enum class Kind { scope, function, other, member_init };
    std::vector<Kind> stack;  // one per open brace
    std::vector<Function> out;
    std::string head;         // text at scope level since the last ; { or }
    int head_line = 0;        // the line of head's first non-blank character
    int line = 1, body_depth = 0, body_start = 0;
    std::string body_name;
    auto at_scope_level = [&] { return std::all_of(stack.begin(), stack.end(), [](Kind k) { return k == Kind::scope; }); };
    for (const char c : src) {
        if (c == '\n') ++line;
        if (!at_scope_level()) {
            if (c == '{') stack.push_back(stack.back() == Kind::member_init ? Kind::member_init : Kind::other);
            if (c == '}') {
                const Kind closed = stack.back();
                stack.pop_back();
                if (closed == Kind::function && stack.size() == std::size_t(body_depth))
                    out.push_back({shown, body_name, body_start, line - body_start + 1});
                if (closed == Kind::member_init && at_scope_level()) head += "{}";  // back to the signature
                else if (at_scope_level()) head.clear();
            }
            continue;
        }
        if (c == ';' || c == '}') {
            if (c == '}' && !stack.empty()) stack.pop_back();
            head.clear();
            continue;
        }
        if (c != '{') {
            if (trim(head).empty() && !std::isspace((unsigned char)c)) head_line = line;
            head += c;
            continue;
        }
        static const std::regex scope_head(R"(^(template\s*<.*>\s*)?(namespace\b|extern\s*$|(class|struct|union)\b[^(]*$))");
        static const std::regex enum_head(R"(^(typedef\s+)?enum\b)");
        const std::string h = trim(head);
        const char last = h.empty() ? ' ' : h.back();
        if (std::regex_search(h, scope_head)) {
            stack.push_back(Kind::scope);
            head.clear();
        } else if (std::regex_search(h, enum_head) || h.find('(') == std::string::npos) {
            stack.push_back(Kind::other);  // an enum's or a variable's initialiser
        } else if (in_member_initialisers(h) && (std::isalnum((unsigned char)last) || last == '_' || last == '>')) {
            stack.push_back(Kind::member_init);
        } else {
            stack.push_back(Kind::function);
            body_depth = int(stack.size()) - 1;
            body_start = head_line;
            body_name = function_name(h);
        }
    }
    return out;
}

bool is_source(const fs::path& p) { return p.extension() == ".cpp" || p.extension() == ".h"; }

}  // namespace

int main(int argc, char** argv) {
    int max_lines = 80;
    long min_functions = 0;
    std::vector<std::string> exempt, roots;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if ((a == "--max-lines" || a == "--exempt" || a == "--min-functions") && i + 1 < argc) {
            if (a == "--exempt") exempt.push_back(argv[++i]);
            else if (a == "--min-functions") min_functions = std::atol(argv[++i]);
            else max_lines = std::atoi(argv[++i]);
        } else if (a == "-h" || a == "--help" || a.rfind("--", 0) == 0) {
            std::fprintf(a.rfind("--", 0) == 0 && a != "--help" ? stderr : stdout,
                         "usage: lungtrack-long-functions [--max-lines N] [--min-functions M] [--exempt PATH]... PATH...\n");
            return a == "--help" || a == "-h" ? 0 : 2;
        } else {
            roots.push_back(a);
        }
    }
    if (roots.empty() || max_lines <= 0) {
        std::fprintf(stderr, "usage: lungtrack-long-functions [--max-lines N] [--min-functions M] [--exempt PATH]... PATH...\n");
        return 2;
    }
    std::vector<Function> found;
    std::size_t files = 0, functions = 0;
    for (const std::string& root : roots) {
        std::vector<fs::path> paths;
        if (fs::is_directory(root)) {
            for (const auto& e : fs::recursive_directory_iterator(root))
                if (e.is_regular_file() && is_source(e.path())) paths.push_back(e.path());
        } else if (fs::is_regular_file(root)) {
            paths.push_back(root);
        } else {
            std::fprintf(stderr, "lungtrack-long-functions: %s: no such file or folder\n", root.c_str());
            return 2;
        }
        std::sort(paths.begin(), paths.end());
        for (const fs::path& p : paths) {
            ++files;
            for (Function& f : functions_in(p, p.generic_string())) {
                ++functions;
                if (f.lines > max_lines) found.push_back(f);
            }
        }
    }
    std::sort(found.begin(), found.end(), [](const Function& a, const Function& b) { return a.lines > b.lines; });
    int failing = 0;
    for (const Function& f : found) {
        const bool ex = std::any_of(exempt.begin(), exempt.end(), [&](const std::string& e) {
            return f.file.size() >= e.size() && f.file.compare(f.file.size() - e.size(), e.size(), e) == 0;
        });
        failing += !ex;
        std::printf("%s:%d: %s: %d lines%s\n", f.file.c_str(), f.first_line, f.name.c_str(), f.lines, ex ? " (exempt)" : "");
    }
    std::printf("%zu files, %zu functions, %zu over %d lines, %d not exempt\n", files, functions, found.size(), max_lines,
                failing);
    if (long(functions) < min_functions) {
        std::printf("only %zu functions found, %ld expected at least: the scan is lost\n", functions, min_functions);
        return 1;
    }
    return failing ? 1 : 0;
}
