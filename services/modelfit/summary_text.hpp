#pragma once
// What flight-fit says on the terminal: the verdict, each named effect with its parameters and
// standard errors, the held-out improvement per channel, and why the strongest refused
// candidates were refused. The JSON (summary_json.hpp) is the record; this is for a person.
#include <string>

#include "diagnose.hpp"
#include "source_report.hpp"

namespace flight::modelfit {

std::string summary_text(const Diagnosis& d, const SourceReport& coverage);

}  // namespace flight::modelfit
