#include "app/exit_status.h"

#include <exception>
#include <new>

#include "core/errors.h"
#include "core/printable.h"

namespace lt {

const std::vector<ExitStatusRow>& exit_status_rows() {
    static const std::vector<ExitStatusRow> rows = {
        {ExitStatus::Ok, "done"},
        {ExitStatus::Bug, "a bug (internal error): please report it"},
        {ExitStatus::BadInput, "bad input or usage: one line naming the file or option and the problem"},
        {ExitStatus::CannotWrite, "a file could not be written (full disk, read-only folder, a folder in the way): one line naming it"},
        {ExitStatus::NoGl, "no usable OpenGL 4.5 (no context, or the driver refused a shader or call); --backend cpu works without"},
        {ExitStatus::OutOfMemory, "out of memory"},
    };
    return rows;
}

std::string exit_status_table() {
    std::string s;
    for (const ExitStatusRow& r : exit_status_rows()) s += "  " + std::to_string(int(r.status)) + "  " + r.meaning + "\n";
    return s;
}

ExitStatus report_current_exception(const std::string& cmd_raw, std::FILE* err) {
    const std::string cmd = printable(cmd_raw);
    try {
        throw;
    } catch (const InputError& e) {
        std::fprintf(err, "lungtrack %s: error: %s\n", cmd.c_str(), e.what());
        return ExitStatus::BadInput;
    } catch (const UsageError& e) {  // may quote what the user typed: escaped too
        std::fprintf(err, "lungtrack %s: error: %s\n", cmd.c_str(), printable(e.what()).c_str());
        return ExitStatus::BadInput;
    } catch (const OutputError& e) {  // escaped, hence one line, like InputError
        std::fprintf(err, "lungtrack %s: error: cannot write %s\n", cmd.c_str(), e.what());
        return ExitStatus::CannotWrite;
    } catch (const GlError& e) {
        std::fprintf(err, "lungtrack %s: GL error: %s\n", cmd.c_str(), printable(e.what()).c_str());
        return ExitStatus::NoGl;
    } catch (const std::bad_alloc&) {
        std::fprintf(err, "lungtrack %s: error: out of memory\n", cmd.c_str());
        return ExitStatus::OutOfMemory;
    } catch (const std::exception& e) {
        std::fprintf(err, "lungtrack %s: internal error: %s\n", cmd.c_str(), printable(e.what()).c_str());
        return ExitStatus::Bug;
    } catch (...) {
        std::fprintf(err, "lungtrack %s: internal error: an unknown exception\n", cmd.c_str());
        return ExitStatus::Bug;
    }
}

}  // namespace lt
