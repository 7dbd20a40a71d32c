#include "study/variants.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <functional>
#include <stdexcept>

#include "sim/scene_file.hpp"
#include "sim/units.hpp"
#include "study/scene_edit.hpp"

namespace uavform::study {

struct VariantMaker::Impl {
  const StudySpec& spec;
  toml::table base;
  Scenario base_scene;
  std::vector<std::string> columns;
  std::vector<std::string> uav_ids;  // of the base scene
};

namespace {

// One draw of a distribution that is not a jitter.
double Draw(const RandomKey& rk, DrawStream& d) {
  const auto& p = rk.params;
  switch (rk.dist) {
    case Distribution::kUniform: return p[0] + (p[1] - p[0]) * d.Uniform01();
    case Distribution::kLogUniform: return std::exp(std::log(p[0]) + (std::log(p[1]) - std::log(p[0])) * d.Uniform01());
    case Distribution::kNormal: return p[0] + p[1] * d.Normal();
    default: return 0;
  }
}

double Jitter(const RandomKey& rk, DrawStream& d, int component) {
  const double p = rk.params[rk.params.size() == 3 ? component : 0];
  return rk.dist == Distribution::kJitterNormal ? p * d.Normal() : p * (2.0 * d.Uniform01() - 1.0);
}

int Components(KeyKind k) { return k == KeyKind::kVector3 ? 3 : 1; }

void AddColumns(std::vector<std::string>& cols, const std::string& name, KeyKind kind) {
  if (kind == KeyKind::kVector3) {
    for (int i = 0; i < 3; ++i) cols.push_back(name + "[" + std::to_string(i) + "]");
  } else {
    cols.push_back(name);
  }
}

// The default of a per-UAV key the base scene leaves out.
std::vector<double> UavDefault(const Scenario& s, const std::string& sub) {
  if (sub == "speed_mps") return {s.cruise_velocity_mps.norm()};
  if (sub == "heading_deg") return {RadToDeg(std::atan2(s.cruise_velocity_mps.y(), s.cruise_velocity_mps.x()))};
  return {0.0};  // gamma_deg
}

// Replaces the base's UAVs and slots with a generated cloud; returns N.
// Throws std::runtime_error when the UAVs do not fit the box.
int MakeCloud(const CloudSpec& c, const Scenario& base_scene, toml::table& t, DrawStream& d) {
  const int n = c.n_uav_min + static_cast<int>(d.NextBits() % static_cast<std::uint64_t>(c.n_uav_max - c.n_uav_min + 1));
  const Eigen::Vector3d centre = base_scene.uavs.front().position_m;
  std::vector<Eigen::Vector3d> p;
  for (int u = 0; u < n; ++u) {
    Eigen::Vector3d x;
    bool placed = false;
    for (int attempt = 0; attempt < 2000 && !placed; ++attempt) {
      for (int a = 0; a < 3; ++a) x[a] = centre[a] + c.box_m[a] * (d.Uniform01() - 0.5);
      placed = true;
      for (const auto& q : p) placed = placed && (q - x).norm() >= c.min_spacing_m;
    }
    if (!placed) {
      throw std::runtime_error("cloud: cannot place " + std::to_string(n) + " UAVs " + std::to_string(c.min_spacing_m) +
                               " m apart in the box (UAV " + std::to_string(u + 1) + " found no room)");
    }
    p.push_back(x);
  }
  toml::array uavs;
  for (int u = 0; u < n; ++u) {
    toml::table ut;
    ut.insert("id", "u" + std::to_string(u + 1));
    ut.insert("position_m", toml::array{p[u].x(), p[u].y(), p[u].z()});
    uavs.push_back(std::move(ut));
  }
  t.insert_or_assign("uav", std::move(uavs));
  // Slots: a grid behind the leader, as square as N - 1 allows.
  const int m = n - 1;
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(m))));
  toml::array slots;
  for (int k = 0; k < m; ++k) {
    const int row = k / cols, col = k % cols;
    slots.push_back(toml::array{-(row + 1) * c.slot_spacing_m, (col - 0.5 * (cols - 1)) * c.slot_spacing_m, 0.0});
  }
  toml::table* f = t["formation"].as_table();
  if (!f) {
    t.insert("formation", toml::table{});
    f = t["formation"].as_table();
  }
  f->insert_or_assign("slots_m", std::move(slots));
  // The base's pins name its own UAVs; the cloud's are chosen by the solver.
  if (toml::table* a = t["assignment"].as_table()) {
    a->erase("leader");
    a->erase("slots");
    a->insert_or_assign("solver", n <= 8 ? "exhaustive" : "polynomial");
  }
  return n;
}

// K = 1 - N c d > 0 on every axis: scales the scene's c and d (as the grid
// and the random keys left them) together where N c d would exceed the
// cloud's max_cd_product; returns the factor (1 when K needed no help).
double ScaleCouplingForCloud(const CloudSpec& c, const Scenario& base_scene, toml::table& t, int n) {
  auto get = [&](const char* key, const Eigen::Vector3d& base_value) {
    const auto v = detail::GetValue(t, key);
    if (!v) return base_value;
    return v->size() == 1 ? Eigen::Vector3d::Constant((*v)[0]) : Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]);
  };
  const Eigen::Vector3d cv = get("game.c", base_scene.weights.c), dv = get("game.d", base_scene.weights.d);
  const double worst = (n - 1) * cv.cwiseProduct(dv).maxCoeff();
  if (!(worst > c.max_cd_product)) return 1.0;
  const double scale = std::sqrt(c.max_cd_product / worst);
  const Eigen::Vector3d cc = scale * cv, dd = scale * dv;
  detail::SetValue(t, "game.c", KeyKind::kVector3, {cc.x(), cc.y(), cc.z()});
  detail::SetValue(t, "game.d", KeyKind::kVector3, {dd.x(), dd.y(), dd.z()});
  return scale;
}

}  // namespace

VariantMaker::VariantMaker(const StudySpec& spec) : impl_(new Impl{spec, {}, {}, {}, {}}) {
  try {
    impl_->base = toml::parse(spec.base_text, spec.base_source);
    impl_->base_scene = ParseScene(spec.base_text, spec.base_source);
  } catch (const std::exception& e) {
    throw StudyError(spec.base_source + ": the base scene cannot be read: " + e.what());
  }
  for (const auto& u : impl_->base_scene.uavs) impl_->uav_ids.push_back(u.id);
  auto add = [&](const VariedKey& k) {
    if (!k.per_uav) {
      AddColumns(impl_->columns, k.key, k.kind);
    } else if (!spec.cloud) {
      for (const auto& id : impl_->uav_ids) AddColumns(impl_->columns, "uav[" + id + "]." + k.key.substr(4), k.kind);
    }
  };
  for (const GridAxis& g : spec.grid) add(g.key);
  for (const RandomKey& r : spec.random) add(r.key);
  if (spec.cloud) {
    impl_->columns.push_back("cloud.n_uav");
    impl_->columns.push_back("cloud.cd_scale");
  }
}

VariantMaker::~VariantMaker() = default;

const std::vector<std::string>& VariantMaker::columns() const { return impl_->columns; }

namespace {

// One variant in the making: its scene table and the values it records.
struct Draft {
  toml::table t;
  std::vector<double> grid_vals, random_vals;
  std::string cloud_problem;
  int cloud_n = 0;
  double cloud_scale = 1.0;
};

// The index whose streams give the variant's random values: its own, or,
// with common_draws, its sample's (the same at every grid point).
long DrawIndex(const StudySpec& s, long index) { return s.common_draws ? index % s.samples : index; }

// Sets a per-UAV key on every [[uav]] table, recording its values (not for a cloud).
void SetPerUav(const StudySpec& s, Draft& d, const VariedKey& k,
               const std::function<std::vector<double>(toml::table&)>& value, std::vector<double>& record) {
  toml::array* uavs = detail::UavArray(d.t);
  if (!uavs) return;
  for (size_t u = 0; u < uavs->size(); ++u) {
    toml::table* ut = uavs->get(u)->as_table();
    if (!ut) continue;
    const std::vector<double> x = value(*ut);
    detail::SetValue(*ut, k.key.substr(4), k.kind, x);
    if (!s.cloud) {
      for (int c = 0; c < Components(k.kind); ++c) record.push_back(k.kind == KeyKind::kInteger ? std::llround(x[c]) : x[c]);
    }
  }
}

// The grid point's values: the last axis varies fastest.
void ApplyGrid(const StudySpec& s, long index, Draft& d) {
  long g = index / s.samples;
  std::vector<size_t> pick(s.grid.size());
  for (size_t a = s.grid.size(); a-- > 0;) {
    pick[a] = static_cast<size_t>(g % static_cast<long>(s.grid[a].values.size()));
    g /= static_cast<long>(s.grid[a].values.size());
  }
  for (size_t a = 0; a < s.grid.size(); ++a) {
    const GridAxis& ax = s.grid[a];
    const std::vector<double>& x = ax.values[pick[a]];
    if (IsCategorical(ax.key.kind)) {
      detail::SetLabel(d.t, ax.key.key, ax.key.kind, ax.labels[pick[a]]);
      d.grid_vals.push_back(x[0]);  // the value's place among the labels
    } else if (ax.key.per_uav) {
      SetPerUav(s, d, ax.key, [&](toml::table&) { return x; }, d.grid_vals);
    } else {
      detail::SetValue(d.t, ax.key.key, ax.key.kind, x);
      for (double c : x) d.grid_vals.push_back(c);
    }
  }
}

// Every random key's draw from its stream (seed, draw index, key).
void ApplyRandom(const StudySpec& s, const Scenario& base_scene, long index, Draft& d) {
  for (const RandomKey& rk : s.random) {
    DrawStream stream(s.seed, DrawIndex(s, index), rk.key.key);
    const bool jitter = rk.dist == Distribution::kJitterNormal || rk.dist == Distribution::kJitterUniform;
    const int nc = Components(rk.key.kind);
    auto drawn = [&](const std::vector<double>& base_value) {
      std::vector<double> x(nc);
      if (jitter) {
        for (int c = 0; c < nc; ++c) x[c] = base_value[base_value.size() == 1 ? 0 : c] + Jitter(rk, stream, c);
      } else {
        const double one = Draw(rk, stream);  // a scalar distribution sets every component to one draw
        for (int c = 0; c < nc; ++c) x[c] = rk.key.kind == KeyKind::kInteger ? static_cast<double>(std::llround(one)) : one;
      }
      return x;
    };
    if (rk.key.per_uav) {
      const std::string sub = rk.key.key.substr(4);
      SetPerUav(s, d, rk.key,
                [&](toml::table& ut) {
                  const auto have = detail::GetValue(ut, sub);
                  return drawn(have ? *have : UavDefault(base_scene, sub));
                },
                d.random_vals);
    } else {
      const auto have = detail::GetValue(d.t, rk.key.key);
      const std::vector<double> x = drawn(have ? *have : std::vector<double>(nc, 0.0));
      detail::SetValue(d.t, rk.key.key, rk.key.kind, x);
      for (double c : x) d.random_vals.push_back(c);
    }
  }
}

// A variant in turbulence flies its own realisation of it, from its draw
// index like every other draw, unless the study varies turbulence.seed.
void ApplyTurbulenceSeed(const StudySpec& s, long index, Draft& d) {
  for (const GridAxis& g : s.grid) {
    if (g.key.key == "turbulence.seed") return;
  }
  for (const RandomKey& r : s.random) {
    if (r.key.key == "turbulence.seed") return;
  }
  toml::table* tu = d.t["turbulence"].as_table();
  if (!tu) return;
  const toml::node* model = tu->get("model");
  if (model && model->value<std::string>() == "none") return;
  DrawStream stream(s.seed, DrawIndex(s, index), "turbulence.seed");
  tu->insert_or_assign("seed", static_cast<int64_t>(stream.NextBits() >> 11));
}

// The variant from its draft: its own name and description, and its values.
Variant Finish(const StudySpec& s, long index, Draft& d, bool scene_text) {
  Variant v;
  v.index = index;
  // Each variant is its own scene: its own name (the default output folder).
  d.t.insert_or_assign("name", s.name + "_" + std::to_string(index));
  d.t.insert_or_assign("description", "variant " + std::to_string(index) + " of study " + s.name);
  v.varied = d.grid_vals;
  v.varied.insert(v.varied.end(), d.random_vals.begin(), d.random_vals.end());
  if (s.cloud) {
    v.varied.push_back(d.cloud_n);
    v.varied.push_back(d.cloud_scale);
  }
  if (!scene_text) return v;
  v.scene_toml = "# Variant " + std::to_string(index) + " of study " + s.name + " (" + s.source +
                 "), made by uavform study scene.\n";
  if (!d.cloud_problem.empty()) {
    // Not a scene: the study records the variant as invalid with this reason.
    v.scene_toml += "# No scene: " + d.cloud_problem + "\n";
    v.problem = d.cloud_problem;
    return v;
  }
  v.scene_toml += detail::Format(d.t);
  return v;
}

}  // namespace

Variant VariantMaker::Make(long index) const { return Build(index, true); }

std::vector<double> VariantMaker::Varied(long index) const { return Build(index, false).varied; }

Variant VariantMaker::Build(long index, bool scene_text) const {
  const StudySpec& s = impl_->spec;
  if (index < 0 || index >= s.variant_count()) {
    throw std::out_of_range("study " + s.name + " has variants 0.." + std::to_string(s.variant_count() - 1) + ", not " +
                            std::to_string(index));
  }
  Draft d{impl_->base, {}, {}, {}, 0, 1.0};
  if (s.cloud) {
    DrawStream stream(s.seed, DrawIndex(s, index), "cloud");
    try {
      d.cloud_n = MakeCloud(*s.cloud, impl_->base_scene, d.t, stream);
    } catch (const std::runtime_error& e) {
      d.cloud_problem = e.what();
    }
  }
  ApplyGrid(s, index, d);
  ApplyRandom(s, impl_->base_scene, index, d);
  ApplyTurbulenceSeed(s, index, d);
  // After the grid and the random keys, which may have set c and d.
  if (s.cloud && d.cloud_problem.empty()) d.cloud_scale = ScaleCouplingForCloud(*s.cloud, impl_->base_scene, d.t, d.cloud_n);
  return Finish(s, index, d, scene_text);
}

}  // namespace uavform::study
