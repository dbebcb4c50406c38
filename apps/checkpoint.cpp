#include "apps/checkpoint.h"

#include "micro/input_error.h"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace mhbs::app
{
  void declare_work_queue_parameters(ParameterSet &prm, const std::string &parallel, const std::string &stop_after,
                                     const std::string &items)
  {
    prm.declare_integer(parallel, 1, 1, 64, items + " at once, one thread each (results are the same for any value)");
    prm.declare_integer(stop_after, 0, 0, 1000000,
                        "stop after this many finished " + items +
                            " (0: run them all); the output then holds the checkpoint, and the same command with "
                            "--resume continues it");
  }

  nlohmann::json defining_parameters(const ParameterSet &prm, const std::vector<std::string> &free)
  {
    nlohmann::json p = nlohmann::json::object();
    for (const auto &[path, value] : prm.values())
      if (path.rfind("output/", 0) != 0 && std::find(free.begin(), free.end(), path) == free.end())
        p[path] = value;
    return p;
  }

  nlohmann::json read_checkpoint(const ParameterSet &prm, const std::string &path, const std::vector<std::string> &free,
                                 const std::string &what)
  {
    std::ifstream      in(path);
    nlohmann::json     j;
    std::ostringstream text;
    text << in.rdbuf();
    try
      {
        j = nlohmann::json::parse(text.str());
      }
    catch (const std::exception &)
      {
        throw InputError("--resume", path, "unreadable " + what + " checkpoint; allowed: run without --resume");
      }
    const nlohmann::json now = defining_parameters(prm, free), then = j.value("parameters", nlohmann::json::object());
    for (const auto &[key, value] : now.items())
      if (!then.contains(key) || then[key] != value)
        throw InputError(key, value.get<std::string>(),
                         "changed since the interrupted " + what + " (was '" +
                             (then.contains(key) ? then[key].get<std::string>() : std::string("not set")) +
                             "'); allowed: the same parameters with --resume, or a run without it");
    return j;
  }
} // namespace mhbs::app
