// Split-and-merge line extraction (iterative end-point fit, Pavlidis & Horowitz 1974; see Nguyen et al.
// 2005) over ordered scan points, with total-least-squares refits of every segment.
#include "rpk/scan2d/line_extraction.hpp"

#include <algorithm>
#include <cmath>

#include "rpk/core/error.hpp"

namespace rpk::scan2d {
namespace {

struct Range {
  std::size_t first, last;
};

double max_tls_distance(const std::vector<Eigen::Vector2d>& p, std::size_t a, std::size_t b, const Eigen::Vector2d& n,
                        double offset) {
  double m = 0.0;
  for (std::size_t i = a; i <= b; ++i) m = std::max(m, std::abs(n.dot(p[i]) - offset));
  return m;
}

}  // namespace

void fit_line_tls(const std::vector<Eigen::Vector2d>& p, std::size_t first, std::size_t last, Eigen::Vector2d& normal,
                  double& offset, double& rms) {
  const double n = double(last - first + 1);
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (std::size_t i = first; i <= last; ++i) c += p[i];
  c /= n;
  double sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (std::size_t i = first; i <= last; ++i) {
    const Eigen::Vector2d d = p[i] - c;
    sxx += d.x() * d.x();
    syy += d.y() * d.y();
    sxy += d.x() * d.y();
  }
  // The line direction is the major axis of the scatter: angle 0.5 atan2(2 sxy, sxx - syy).
  const double phi = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  const Eigen::Vector2d dir(std::cos(phi), std::sin(phi));
  normal = Eigen::Vector2d(-dir.y(), dir.x());
  offset = normal.dot(c);
  double ss = 0.0;
  for (std::size_t i = first; i <= last; ++i) {
    const double d = normal.dot(p[i]) - offset;
    ss += d * d;
  }
  rms = std::sqrt(ss / n);
}

std::vector<LineSegment2D> extract_lines(const std::vector<Eigen::Vector2d>& p, const LineExtractionSettings& s) {
  if (!(s.distance_threshold > 0.0)) throw InvalidArgument("extract_lines: distance_threshold must be > 0");
  std::vector<LineSegment2D> out;
  if (p.size() < 2) return out;
  // 1. Runs of consecutive points without gaps.
  std::vector<Range> runs;
  std::size_t start = 0;
  for (std::size_t i = 1; i <= p.size(); ++i) {
    const bool brk = i == p.size() ||
                     (p[i] - p[i - 1]).norm() > s.max_gap + s.max_gap_range_factor * p[i].norm();
    if (brk) {
      runs.push_back({start, i - 1});
      start = i;
    }
  }
  // 2. Split: recursively cut a range at the point farthest from the chord between its ends.
  std::vector<Range> pieces;
  for (const auto& run : runs) {
    std::vector<Range> stack{run};
    std::vector<Range> local;
    while (!stack.empty()) {
      const Range r = stack.back();
      stack.pop_back();
      if (r.last - r.first + 1 < 2) continue;
      const Eigen::Vector2d a = p[r.first], b = p[r.last];
      const Eigen::Vector2d d = b - a;
      const double len = d.norm();
      std::size_t worst = r.first;
      double worst_d = 0.0;
      for (std::size_t i = r.first + 1; i < r.last; ++i) {
        const double dist = len > 1e-12 ? std::abs(d.x() * (p[i].y() - a.y()) - d.y() * (p[i].x() - a.x())) / len
                                         : (p[i] - a).norm();
        if (dist > worst_d) {
          worst_d = dist;
          worst = i;
        }
      }
      if (worst_d > s.distance_threshold && worst > r.first && worst < r.last) {
        // Pushed in reverse so pieces come out in beam order.
        stack.push_back({worst, r.last});
        stack.push_back({r.first, worst});
      } else {
        local.push_back(r);
      }
    }
    // 3. Merge neighbours whose union still fits one line within the threshold.
    std::vector<Range> merged;
    for (const auto& r : local) {
      if (!merged.empty()) {
        Range u{merged.back().first, r.last};
        Eigen::Vector2d n;
        double off, rms;
        fit_line_tls(p, u.first, u.last, n, off, rms);
        if (max_tls_distance(p, u.first, u.last, n, off) <= s.distance_threshold) {
          merged.back() = u;
          continue;
        }
      }
      merged.push_back(r);
    }
    pieces.insert(pieces.end(), merged.begin(), merged.end());
  }
  // 4. A split point is shared by the two pieces it separates; give it to the one whose line it fits.
  for (std::size_t i = 0; i + 1 < pieces.size(); ++i) {
    Range& a = pieces[i];
    Range& b = pieces[i + 1];
    if (a.last != b.first || a.last - a.first < 2 || b.last - b.first < 2) continue;
    const std::size_t k = a.last;
    Eigen::Vector2d na, nb;
    double oa, ob, rms;
    fit_line_tls(p, a.first, k - 1, na, oa, rms);
    fit_line_tls(p, k + 1, b.last, nb, ob, rms);
    if (std::abs(na.dot(p[k]) - oa) <= std::abs(nb.dot(p[k]) - ob)) ++b.first;
    else --a.last;
  }
  // 5. TLS refit, endpoints as projections of the end points, filters.
  for (const auto& r : pieces) {
    if (r.last - r.first + 1 < std::max<std::size_t>(2, s.min_points)) continue;
    LineSegment2D seg;
    fit_line_tls(p, r.first, r.last, seg.normal, seg.offset, seg.rms);
    seg.first = r.first;
    seg.last = r.last;
    seg.start = p[r.first] - (seg.normal.dot(p[r.first]) - seg.offset) * seg.normal;
    seg.end = p[r.last] - (seg.normal.dot(p[r.last]) - seg.offset) * seg.normal;
    if (seg.length() < s.min_length) continue;
    out.push_back(seg);
  }
  return out;
}

}  // namespace rpk::scan2d
