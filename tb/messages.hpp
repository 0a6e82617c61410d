// How clothsim shows SystemC's reports: a failure or a warning is one line
// naming the problem (the report's message: no source file, process or time);
// with verbose, SystemC's full report (file and line, process, simulated time)
// follows it on stderr.
#pragma once

#include <exception>
#include <string>

namespace clothsoc::tb {

// Installs a SystemC report handler for a command-line tool called `program`:
// an info or warning SystemC would display prints as "PROGRAM: warning: MSG"
// (or "info:") on stderr, one line, and with verbose the full report after it;
// everything else a report does (log, throw, stop, abort) is SystemC's default.
// An error is thrown as before: print it with print_error().
void install_report_handler(const std::string& program, bool verbose);
// As given to install_report_handler (false before).
bool verbose_reports();

// The one line for a failure: an sc_core::sc_report's message (prefixed with its
// message type when the type is SystemC's own rather than clothsoc's), or
// e.what() for another exception; line breaks folded into "; ".
std::string short_message(const std::exception& e);
// SystemC's full report of an sc_core::sc_report (severity, type, message, file
// and line, process and simulated time when it came from a process), one item a
// line; empty for another exception.
std::string full_report(const std::exception& e);

// "PROGRAM: error: " + short_message(e) on stderr, and with verbose_reports()
// the full report after it.
void print_error(const std::exception& e);

} // namespace clothsoc::tb
