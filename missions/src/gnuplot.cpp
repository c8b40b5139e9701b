#include "gnuplot.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace tubewalk::missions {

std::string gpQuote(const std::string& path) {
  std::string q = "'";
  for (char c : path) {
    if (c == '\'') q += "''";
    else q += c;
  }
  return q + "'";
}

bool runGnuplot(const std::string& script, std::string* why) {
  char tmpl[] = "/tmp/tubewalk-plot-XXXXXX";
  const int fd = mkstemp(tmpl);
  if (fd < 0) {
    if (why) *why = "cannot create a temporary file";
    return false;
  }
  close(fd);
  const std::string script_path = tmpl;
  const std::string err_path = script_path + ".err";
  {
    std::ofstream out(script_path);
    out << script;
  }
  const std::string cmd = "gnuplot " + script_path + " >/dev/null 2>" + err_path;
  const int rc = std::system(cmd.c_str());
  std::ostringstream err;
  {
    std::ifstream in(err_path);
    err << in.rdbuf();
  }
  std::remove(script_path.c_str());
  std::remove(err_path.c_str());
  if (rc != 0) {
    if (why) *why = (rc == 127 * 256 || err.str().find("not found") != std::string::npos) ? "gnuplot not found" : err.str();
    return false;
  }
  return true;
}

bool runGnuplotIn(const std::string& dir, const std::string& name, const std::string& script, std::string* why) {
  const std::string path = dir + "/" + name;
  {
    std::ofstream out(path);
    out << script;
    if (!out) {
      if (why) *why = "cannot write " + path;
      return false;
    }
  }
  std::string quoted = "'";
  for (char c : dir) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  quoted += "'";
  const std::string err_path = path + ".err";
  const std::string cmd = "cd " + quoted + " && gnuplot " + name + " >/dev/null 2>" + name + ".err";
  const int rc = std::system(cmd.c_str());
  std::ostringstream err;
  {
    std::ifstream in(err_path);
    err << in.rdbuf();
  }
  std::remove(err_path.c_str());
  if (rc != 0) {
    if (why) *why = (rc == 127 * 256 || err.str().find("not found") != std::string::npos) ? "gnuplot not found" : err.str();
    return false;
  }
  return true;
}

}  // namespace tubewalk::missions
