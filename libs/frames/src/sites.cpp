#include "tidepile/frames/sites.hpp"

#include <fmt/format.h>

#include <cmath>
#include <regex>
#include <sstream>

#include "tidepile/core/constants.hpp"
#include "tidepile/core/error.hpp"

namespace tidepile::frames {

namespace {

/// Ray from the ellipsoid centre along d meets x²/a² + y²/b² + z²/c² = 1 at t = 1/|d/axes|.
Vec3 ellipsoid_surface(const Vec3& semi_axes, const Vec3& d) { return d / d.cwiseQuotient(semi_axes).norm(); }

Vec3 ellipsoid_normal(const Vec3& semi_axes, const Vec3& p) {
  return p.cwiseQuotient(semi_axes.cwiseProduct(semi_axes)).normalized();
}

[[noreturn]] void bad_site(const std::string& token) {
  throw InputError(InputProblem{"", "sites", "'" + token + "'",
                                "p_x, p_y, p_z, -p_x, -p_y, -p_z, lat:LAT:lon:LON (degrees) or dir:X:Y:Z"});
}

double number(const std::string& text, const std::string& token) {
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(x)) bad_site(token);
  return x;
}

/// HDF5-friendly group name: '-' becomes 'm' (minus), other separators '_'.
std::string key_of(const std::string& name) {
  std::string key;
  for (const char c : name) {
    if (c == '-')
      key.push_back('m');
    else
      key.push_back(std::isalnum(static_cast<unsigned char>(c)) || c == '.' ? c : '_');
  }
  return key;
}

Vec3 direction_of(const std::string& token) {
  static const std::regex pole(R"(^(-?)p_([xyz])$)");
  static const std::regex latlon(R"(^lat:([^:]+):lon:([^:]+)$)");
  static const std::regex dir(R"(^dir:([^:]+):([^:]+):([^:]+)$)");
  std::smatch m;
  if (std::regex_match(token, m, pole)) {
    Vec3 d = Vec3::Zero();
    d(m[2].str()[0] - 'x') = m[1].str().empty() ? 1.0 : -1.0;
    return d;
  }
  if (std::regex_match(token, m, latlon)) {
    const double lat = number(m[1], token) * rad_per_deg, lon = number(m[2], token) * rad_per_deg;
    if (std::abs(lat) > pi / 2) bad_site(token);
    return {std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat)};
  }
  if (std::regex_match(token, m, dir)) {
    const Vec3 d(number(m[1], token), number(m[2], token), number(m[3], token));
    if (!(d.norm() > 0)) bad_site(token);
    return d.normalized();
  }
  bad_site(token);
}

}  // namespace

Vec3 BodyShape::to_bdy(const Vec3& construction_point) const {
  return construction_axes.transpose() * (construction_point - construction_com_m);
}

Site site_along(const std::string& name, const Vec3& direction_bdy, const BodyShape& shape) {
  const Vec3 p = ellipsoid_surface(shape.semi_axes_m, shape.direction_to_construction(direction_bdy));
  const Vec3 n_bdy = shape.construction_axes.transpose() * ellipsoid_normal(shape.semi_axes_m, p);
  return {name, key_of(name), p, make_local_frame(shape.to_bdy(p), n_bdy)};
}

std::vector<Site> parse_sites(const std::string& list, const BodyShape& shape) {
  std::vector<Site> sites;
  std::stringstream in(list);
  for (std::string token; std::getline(in, token, ',');) {
    token.erase(0, token.find_first_not_of(' '));
    token.erase(token.find_last_not_of(' ') + 1);
    if (token.empty()) continue;
    sites.push_back(site_along(token, direction_of(token), shape));
    for (std::size_t i = 0; i + 1 < sites.size(); ++i)
      if (sites[i].key == sites.back().key) bad_site(token + " (given twice)");
  }
  if (sites.empty()) bad_site(list);
  return sites;
}

}  // namespace tidepile::frames
