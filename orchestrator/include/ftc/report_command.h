#pragma once
#include <string>
#include <vector>

namespace ftc {
/// `ftc report DIR...`: runs report/ftc_report.py (matplotlib from Debian's python3-matplotlib)
/// with /usr/bin/python3 (FTC_PYTHON overrides; FTC_REPORT_SCRIPT overrides the script).
int RunReport(const std::vector<std::string>& dirs, const std::string& out, bool quiet = false);
}  // namespace ftc
