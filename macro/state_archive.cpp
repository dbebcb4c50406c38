#include "macro/state_archive.h"

#include "micro/input_error.h"

#include <algorithm>
#include <sstream>

namespace mhbs::macro
{
  void StateArchive::add(const ModelState &s)
  {
    auto it = std::find(models.begin(), models.end(), s.model);
    if (it == models.end())
      it = models.insert(models.end(), s.model);
    index.insert(index.end(),
                 {std::int64_t(it - models.begin()), std::int64_t(s.reals.size()), std::int64_t(s.integers.size())});
    reals.insert(reals.end(), s.reals.begin(), s.reals.end());
    integers.insert(integers.end(), s.integers.begin(), s.integers.end());
  }

  std::string StateArchive::models_text() const
  {
    std::string t;
    for (const auto &m : models)
      t += (t.empty() ? "" : "\n") + m;
    return t;
  }

  void StateArchive::set_models_text(const std::string &text)
  {
    models.clear();
    std::istringstream in(text);
    for (std::string m; std::getline(in, m);)
      models.push_back(m);
  }

  ModelState StateArchive::Reader::next()
  {
    auto bad = [](const std::string &why) { throw InputError("checkpoint: the Gauss-point states " + why); };
    if (state_ >= a_.size())
      bad("are fewer than the Gauss points; allowed: the same mesh and -np as the run that wrote it");
    const std::int64_t m = a_.index[3 * state_], nr = a_.index[3 * state_ + 1], ni = a_.index[3 * state_ + 2];
    if (!(m >= 0 && std::size_t(m) < a_.models.size()) || nr < 0 || ni < 0 ||
        std::size_t(nr) > a_.reals.size() - real_ || std::size_t(ni) > a_.integers.size() - integer_)
      bad("are inconsistent (a damaged file?)");
    ModelState s{a_.models[std::size_t(m)], {}, {}};
    s.reals.assign(a_.reals.begin() + long(real_), a_.reals.begin() + long(real_ + std::size_t(nr)));
    s.integers.assign(a_.integers.begin() + long(integer_), a_.integers.begin() + long(integer_ + std::size_t(ni)));
    real_ += std::size_t(nr), integer_ += std::size_t(ni), ++state_;
    return s;
  }
} // namespace mhbs::macro
