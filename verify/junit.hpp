#pragma once
/// @file junit.hpp
/// A folder comparison (folder_compare.hpp) as a JUnit XML file: one
/// <testcase> per image, a <failure> with the reason and the figures for
/// each failing one, read by GitLab, GitHub Actions (through a JUnit
/// reporter action) and Jenkins. With an HTML report (snapshot_report.hpp),
/// a failing case names its difference image as a GitLab / Jenkins
/// attachment ("[[ATTACHMENT|PATH]]" in <system-out>). GL-free.

#include <filesystem>
#include <optional>
#include <string>

#include "verify/folder_compare.hpp"
#include "verify/snapshot_report.hpp"

namespace uavform::verify {

/// The JUnit XML document (pure). suite names the <testsuite> and is every
/// case's classname (GitLab shows the classname as the suite); each case is
/// named by its image path. report_dir: the HTML report's folder as the user
/// gave it, to name difference images as attachments; nullopt for none.
std::string JunitXml(const FolderComparison& c, const ReportText& text, const std::string& suite,
                     const std::optional<std::filesystem::path>& report_dir);

/// JunitXml written atomically to file. Throws std::runtime_error.
void WriteJunit(const std::filesystem::path& file, const FolderComparison& c, const ReportText& text,
                const std::string& suite, const std::optional<std::filesystem::path>& report_dir);

}  // namespace uavform::verify
