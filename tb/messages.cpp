#include "tb/messages.hpp"

#include <systemc>

#include <cstdio>
#include <cstring>

namespace clothsoc::tb {

namespace {

std::string g_program = "clothsim";
bool g_verbose = false;

const char* severity_name(sc_core::sc_severity s) {
  switch (s) {
  case sc_core::SC_INFO:
    return "info";
  case sc_core::SC_WARNING:
    return "warning";
  case sc_core::SC_ERROR:
    return "error";
  case sc_core::SC_FATAL:
  case sc_core::SC_MAX_SEVERITY:
    break;
  }
  return "fatal error";
}

std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) {
    s.pop_back();
  }
  for (std::size_t at = 0; (at = s.find('\n', at)) != std::string::npos;) {
    s.replace(at, 1, "; ");
  }
  return s;
}

// The message of a report, with its type when that says more than "clothsoc".
std::string report_line(const sc_core::sc_report& r) {
  const std::string type = r.get_msg_type() != nullptr ? r.get_msg_type() : "";
  const std::string msg = r.get_msg() != nullptr ? r.get_msg() : "";
  // clothsoc's own types name the module, not the problem; an exception thrown
  // in a process arrives as SystemC's "uncaught exception" with its what().
  const bool own = type.rfind("/clothsoc/", 0) == 0 || type == sc_core::SC_ID_SIMULATION_UNCAUGHT_EXCEPTION_;
  if (msg.empty()) {
    return one_line(type);
  }
  return one_line(own ? msg : type + ": " + msg);
}

void handler(const sc_core::sc_report& r, const sc_core::sc_actions& actions) {
  if ((actions & sc_core::SC_DISPLAY) != 0) {
    std::fflush(stdout); // in order with what the run printed before
    std::fprintf(stderr, "%s: %s: %s\n", g_program.c_str(), severity_name(r.get_severity()), report_line(r).c_str());
    if (g_verbose) {
      std::fprintf(stderr, "%s\n", full_report(r).c_str());
    }
  }
  // Log, stop, abort, throw: as SystemC does them.
  sc_core::sc_report_handler::default_handler(r, actions & ~sc_core::SC_DISPLAY);
}

} // namespace

void install_report_handler(const std::string& program, bool verbose) {
  g_program = program;
  g_verbose = verbose;
  sc_core::sc_report_handler::set_handler(handler);
}

bool verbose_reports() {
  return g_verbose;
}

std::string short_message(const std::exception& e) {
  if (const auto* r = dynamic_cast<const sc_core::sc_report*>(&e)) {
    return report_line(*r);
  }
  return one_line(e.what());
}

std::string full_report(const std::exception& e) {
  const auto* r = dynamic_cast<const sc_core::sc_report*>(&e);
  if (r == nullptr) {
    return {};
  }
  static const char* const names[] = {"Info", "Warning", "Error", "Fatal"};
  const int sev = static_cast<int>(r->get_severity());
  std::string s = std::string(sev >= 0 && sev < 4 ? names[sev] : "Fatal") + ": " + r->get_msg_type();
  if (r->get_msg() != nullptr && *r->get_msg() != '\0') {
    s += std::string(": ") + r->get_msg();
  }
  if (r->get_file_name() != nullptr && *r->get_file_name() != '\0') {
    s += "\nIn file: " + std::string(r->get_file_name()) + ":" + std::to_string(r->get_line_number());
  }
  const char* process = r->get_process_name();
  if (process != nullptr && *process != '\0') {
    s += "\nIn process: " + std::string(process) + " @ " + r->get_time().to_string();
  }
  return s;
}

void print_error(const std::exception& e) {
  std::fflush(stdout);
  std::fprintf(stderr, "%s: error: %s\n", g_program.c_str(), short_message(e).c_str());
  if (g_verbose) {
    const std::string full = full_report(e);
    if (!full.empty()) {
      std::fprintf(stderr, "%s\n", full.c_str());
    }
  }
}

} // namespace clothsoc::tb
