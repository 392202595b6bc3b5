#include "specpoly/render/photon_reference.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "specpoly/render/fresnel.hpp"
#include "specpoly/render/path_measure.hpp"

namespace specpoly::render {

namespace {

constexpr long long kChunk = 1 << 14;  // photons per independently seeded chunk

struct Bounds {
  Vec centre;
  double radius = 0;
};

Bounds sphere_of(const Scene& scene, bool specular) {
  Vec lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    const bool is_specular = scene.materials[scene.material_of[t]].kind != MaterialKind::kDiffuse;
    if (specular && !is_specular) continue;
    for (int i : scene.triangles[t])
      for (int c = 0; c < 3; ++c) {
        lo[c] = std::min(lo[c], scene.positions[i][c]);
        hi[c] = std::max(hi[c], scene.positions[i][c]);
      }
  }
  if (lo.x > hi.x) return {};
  return {(lo + hi) * 0.5, 0.5 * length(hi - lo) * (1 + 1e-9)};
}

// A unit vector orthogonal to w.
Vec orthogonal(const Vec& w) {
  const Vec a = std::abs(w.x) < 0.9 ? Vec{1, 0, 0} : Vec{0, 1, 0};
  return normalize(cross(w, a));
}

}  // namespace

PhotonMap::PhotonMap(const Scene& scene, const EmbreeScene& rays,
                     const std::vector<std::string>& chains, const PhotonSettings& settings,
                     int threads) {
  const Bounds target = sphere_of(scene, true);
  const Bounds all = sphere_of(scene, false);
  radius_ = settings.radius > 0 ? settings.radius : all.radius * 2 / 200;
  origin_ = all.centre - Vec{all.radius, all.radius, all.radius};
  size_t longest = 0;
  std::set<std::string> words(chains.begin(), chains.end());
  for (const auto& c : chains) longest = std::max(longest, c.size());
  if (target.radius == 0 || longest == 0) return;

  std::vector<std::vector<Photon>> chunks;
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    const PointLight& light = scene.lights[l];
    const Vec to_target = target.centre - light.position;
    const double distance = length(to_target);
    // Uniform directions in the cone around the specular surfaces (the whole sphere from inside).
    const double cos_max =
        distance > target.radius
            ? std::sqrt(std::max(0.0, 1 - (target.radius / distance) * (target.radius / distance)))
            : -1;
    const Vec w = distance > 0 ? to_target * (1 / distance) : Vec{0, 0, 1};
    const Vec u = orthogonal(w), v = cross(w, u);
    const double solid_angle = 2 * M_PI * (1 - cos_max);
    const long long count = settings.photons;
    const Vec power = light.intensity * (solid_angle / static_cast<double>(count));
    const long long n_chunks = (count + kChunk - 1) / kChunk;
    std::vector<std::vector<Photon>> local(n_chunks);
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(0LL, n_chunks, [&](long long chunk) {
        std::mt19937_64 rng(settings.seed * 0x9E3779B97F4A7C15ull + l * 0x632BE59BD9B4E019ull +
                            static_cast<std::uint64_t>(chunk));
        std::uniform_real_distribution<double> uniform(0, 1);
        const long long end = std::min(count, (chunk + 1) * kChunk);
        for (long long i = chunk * kChunk; i < end; ++i) {
          const double z = 1 - uniform(rng) * (1 - cos_max);
          const double phi = 2 * M_PI * uniform(rng);
          const double s = std::sqrt(std::max(0.0, 1 - z * z));
          Vec d = w * z + u * (s * std::cos(phi)) + v * (s * std::sin(phi));
          Vec origin = light.position, weight = power;
          int skip = -1;
          std::string letters;
          while (letters.size() <= longest) {
            const Hit hit = rays.intersect(origin, d, skip);
            if (hit.triangle < 0) break;
            const Material& m = scene.materials[scene.material_of[hit.triangle]];
            if (m.kind == MaterialKind::kDiffuse) {
              if (!letters.empty() && words.count(letters))
                local[chunk].push_back({hit.position, weight, d, hit.triangle});
              break;
            }
            if (letters.size() == longest) break;
            const Vec ns = shading_normal(scene, hit.triangle, hit.u, hit.v);
            const double cos_i = std::abs(dot(d, ns));
            char letter = 'R';
            Vec factor = m.specular;
            if (m.kind == MaterialKind::kDielectric) {
              const bool from_outside = dot(d, geometric_normal(scene, hit.triangle)) < 0;
              // Russian roulette on the Fresnel split: the weight stays, the branch is chosen.
              const double f = dielectric_reflectance(m, cos_i, from_outside);
              letter = uniform(rng) < f ? 'R' : 'T';
              if (letter == 'R' && !settings.dielectric_reflection) break;
            } else {
              factor = conductor_reflectance(m, cos_i);
            }
            for (int c = 0; c < 3; ++c) weight[c] *= factor[c];
            Vec out;
            if (!scatter(letter, d, ns, m.int_ior / m.ext_ior, &out)) break;
            letters += letter;
            origin = hit.position;
            d = out;
            skip = hit.triangle;
          }
        }
      });
    });
    for (auto& c : local) chunks.push_back(std::move(c));
  }
  for (auto& c : chunks)
    for (Photon& p : c) photons_.push_back(p);
  for (size_t i = 0; i < photons_.size(); ++i)
    grid_[cell_key(photons_[i].position)].push_back(static_cast<int>(i));
}

long long PhotonMap::cell_key(const Vec& p) const {
  const auto cell = [&](double x, double o) {
    return static_cast<long long>(std::floor((x - o) / radius_));
  };
  const long long x = cell(p.x, origin_.x), y = cell(p.y, origin_.y), z = cell(p.z, origin_.z);
  return (x * 73856093LL) ^ (y * 19349663LL) ^ (z * 83492791LL);
}

Vec PhotonMap::irradiance(const Vec& x, const Vec& facing) const {
  Vec total{0, 0, 0};
  const double r2 = radius_ * radius_;
  std::set<long long> seen;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const long long key = cell_key(x + Vec{dx * radius_, dy * radius_, dz * radius_});
        if (!seen.insert(key).second) continue;
        const auto it = grid_.find(key);
        if (it == grid_.end()) continue;
        for (int i : it->second) {
          const Photon& p = photons_[i];
          const Vec offset = p.position - x;
          const double d2 = dot(offset, offset);
          // Same surface: arriving on the viewed side, and in the tangent plane up to a sliver.
          if (d2 >= r2 || dot(p.direction, facing) >= 0 ||
              std::abs(dot(offset, facing)) > 0.05 * radius_)
            continue;
          // Epanechnikov kernel in the plane, normalised to unit integral.
          const double k = 2 / (M_PI * r2) * (1 - d2 / r2);
          total = total + p.power * k;
        }
      }
  return total;
}

}  // namespace specpoly::render
