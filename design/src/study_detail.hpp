#pragma once
// Private to design/: the study-file reader and output helpers shared by the feasibility sweep
// (study.cpp) and the envelope study (envelope_study.cpp).
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

namespace tubewalk::design::study_detail {

/// A user string as a gnuplot single-quoted string ('' for ', control characters as spaces).
std::string gpText(const std::string& t);
/// 1-based line of a node (0 when unknown).
int lineOf(const YAML::Node& n);
/// Six significant digits.
std::string num(double v);
/// A plain decimal within ±1e12; InputError(field, value, rule, file, line) otherwise.
double readNumber(const YAML::Node& n, const std::string& field, const std::string& file);
std::string readString(const YAML::Node& n, const std::string& field, const std::string& file);
/// Reads a YAML file through the common input guards.
YAML::Node loadYaml(const std::string& path, const std::string& what);
std::vector<std::string> splitPath(const std::string& p);
/// Node at a dotted path of a map tree, or an invalid node.
YAML::Node findPath(const YAML::Node& n, const std::vector<std::string>& keys, std::size_t i);
/// Sets (scale false) or multiplies (scale true; a sequence: every entry) the value at a dotted path.
void setPath(YAML::Node n, const std::vector<std::string>& keys, std::size_t i, double value, bool scale);
/// The path must name a number (or, scalable, an interval) of the problem file.
void checkPath(const YAML::Node& problem, const std::string& path, const std::string& field, const std::string& file,
               int line, bool scalable);

}  // namespace tubewalk::design::study_detail
