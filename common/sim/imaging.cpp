// The only translation unit of nextview_sim that includes OpenCV.
#include "common/sim/imaging.hpp"

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "common/sim/mesh.hpp"
#include "common/sim/rng.hpp"

namespace nextview::sim::detail {
namespace {

constexpr double kLuma[3] = {0.299, 0.587, 0.114};

std::string RandomWord(Rng& rng, int min_syllables, int max_syllables) {
  static const char* kSyllables[] = {"ka",  "lo",  "mi",  "ra",  "te",  "no",  "vi",  "su",  "pe",  "do",
                                     "ri",  "ban", "tor", "zel", "mar", "qui", "fa",  "gro", "lin", "ex",
                                     "ste", "wa",  "chi", "bo",  "nu",  "ty",  "vor", "al",  "pri", "ko"};
  std::string word;
  const int n = rng.Int(min_syllables, max_syllables);
  for (int i = 0; i < n; ++i) word += kSyllables[rng.Int(static_cast<int>(std::size(kSyllables)))];
  return word;
}

int Contrast(Rng& rng, int background) {
  // A level well away from the background, so that edges (and SIFT) have contrast.
  return background > 128 ? rng.Int(0, background - 90) : rng.Int(background + 90, 255);
}

void FitText(cv::Mat& g, const std::string& text, int font, cv::Rect box, int level, int thickness) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, font, 1.0, thickness, &baseline);
  const double scale =
      std::min(box.width / static_cast<double>(size.width), box.height / static_cast<double>(size.height + baseline));
  if (scale <= 0.05) return;
  const int t = std::max(1, static_cast<int>(std::lround(thickness * std::min(scale, 1.5))));
  const cv::Size scaled = cv::getTextSize(text, font, scale, t, &baseline);
  const cv::Point origin(box.x + (box.width - scaled.width) / 2, box.y + (box.height + scaled.height) / 2);
  cv::putText(g, text, origin, font, scale, cv::Scalar(level), t, cv::LINE_AA);
}

/// A background pattern (stripes, dots, a checker band, waves or confetti) at `pattern_level`.
void DrawPattern(cv::Mat& g, Rng& rng, int pattern_level) {
  const int w = g.cols, h = g.rows;
  switch (rng.Int(5)) {
    case 0: {  // diagonal stripes
      const int spacing = rng.Int(10, 24), thick = rng.Int(2, 5);
      for (int x = -h; x < w + h; x += spacing)
        cv::line(g, {x, 0}, {x + h, h}, cv::Scalar(pattern_level), thick, cv::LINE_AA);
      break;
    }
    case 1: {  // jittered dots
      const int spacing = rng.Int(12, 26);
      for (int y = spacing / 2; y < h; y += spacing)
        for (int x = spacing / 2; x < w; x += spacing)
          cv::circle(g, {x + rng.Int(-3, 3), y + rng.Int(-3, 3)}, rng.Int(2, 5), cv::Scalar(pattern_level), -1,
                     cv::LINE_AA);
      break;
    }
    case 2: {  // checker band
      const int cell = rng.Int(8, 20), y0 = rng.Int(0, std::max(0, h - 3 * cell));
      for (int y = y0; y < std::min(h, y0 + 3 * cell); y += cell)
        for (int x = 0; x < w; x += cell)
          if (((x / cell) + (y / cell)) % 2 == 0)
            cv::rectangle(g, cv::Rect(x, y, cell, cell), cv::Scalar(pattern_level), -1);
      break;
    }
    case 3: {  // waves
      const double period = rng.Uniform(20, 60), amp = rng.Uniform(3, 10);
      for (int y0 = 0; y0 < h; y0 += rng.Int(12, 22)) {
        std::vector<cv::Point> line;
        for (int x = 0; x < w; x += 3) line.emplace_back(x, y0 + static_cast<int>(amp * std::sin(x / period * 6.283)));
        cv::polylines(g, line, false, cv::Scalar(pattern_level), rng.Int(1, 3), cv::LINE_AA);
      }
      break;
    }
    default: {  // confetti of shapes
      const int n = std::max(4, w * h / 1500);
      for (int i = 0; i < n; ++i) {
        const cv::Point c(rng.Int(0, w), rng.Int(0, h));
        const int r = rng.Int(3, 12);
        if (rng.Bernoulli(0.5))
          cv::rectangle(g, cv::Rect(c.x, c.y, r, rng.Int(3, 12)), cv::Scalar(pattern_level), -1);
        else
          cv::ellipse(g, c, {r, rng.Int(2, 8)}, rng.Uniform(0, 180), 0, 360, cv::Scalar(pattern_level), -1,
                      cv::LINE_AA);
      }
    }
  }
}

/// An "illustration": a collage of random polygons and ellipses, unique to the print, so
/// that a class has features no other class shares (letters and patterns recur across
/// classes, as on real packaging).
void DrawIllustration(cv::Mat& g, Rng& rng, int bg) {
  const int w = g.cols, h = g.rows;
  const int iw = std::max(12, w * rng.Int(35, 60) / 100), ih = std::max(12, h * rng.Int(30, 50) / 100);
  const cv::Rect area(rng.Int(0, w - iw), rng.Int(0, h - ih), iw, ih);
  cv::Mat picture = g(area);
  picture.setTo(cv::Scalar(rng.Int(40, 220)));
  const int shapes = std::max(6, iw * ih / 250);
  for (int i = 0; i < shapes; ++i) {
    const cv::Scalar level(rng.Int(0, 255));
    const cv::Point c(rng.Int(0, iw), rng.Int(0, ih));
    const int r = rng.Int(3, std::max(4, std::min(iw, ih) / 3));
    if (rng.Bernoulli(0.5)) {
      std::vector<cv::Point> poly;
      for (int k = rng.Int(3, 6); k > 0; --k) poly.emplace_back(c.x + rng.Int(-r, r), c.y + rng.Int(-r, r));
      cv::fillPoly(picture, std::vector<std::vector<cv::Point>>{poly}, level, cv::LINE_AA);
    } else {
      cv::ellipse(picture, c, {r, rng.Int(2, r)}, rng.Uniform(0, 180), 0, 360, level, -1, cv::LINE_AA);
    }
  }
  cv::rectangle(g, area, cv::Scalar(Contrast(rng, bg)), 2);
}

/// Logo: a star with a ring and the brand's initial, in `ink` on `bg`.
void DrawLogo(cv::Mat& g, Rng& rng, const std::string& brand, int bg, int ink) {
  const int w = g.cols, h = g.rows;
  const int r = std::max(6, std::min(w, h) / rng.Int(5, 8));
  const cv::Point c(rng.Int(r, std::max(r, w - r)), rng.Int(r, std::max(r, h / 2)));
  const int spikes = rng.Int(5, 8);
  std::vector<cv::Point> star;
  for (int k = 0; k < 2 * spikes; ++k) {
    const double a = k * 3.14159265 / spikes + rng.Uniform(-0.1, 0.1), rr = (k % 2 ? 0.45 : 1.0) * r;
    star.emplace_back(c.x + static_cast<int>(rr * std::cos(a)), c.y + static_cast<int>(rr * std::sin(a)));
  }
  cv::fillPoly(g, std::vector<std::vector<cv::Point>>{star}, cv::Scalar(ink), cv::LINE_AA);
  cv::circle(g, c, r + 3, cv::Scalar(ink), 2, cv::LINE_AA);
  FitText(g, std::string(1, static_cast<char>(std::toupper(brand[0]))), cv::FONT_HERSHEY_DUPLEX,
          cv::Rect(c.x - r / 3, c.y - r / 3, 2 * r / 3, 2 * r / 3), bg, 2);
}

/// The brand on a banner, and lines of small print below it.
void DrawBrand(cv::Mat& g, Rng& rng, const std::string& brand, int bg, int ink) {
  const int w = g.cols, h = g.rows;
  static const int kFonts[] = {cv::FONT_HERSHEY_SIMPLEX, cv::FONT_HERSHEY_DUPLEX, cv::FONT_HERSHEY_COMPLEX,
                               cv::FONT_HERSHEY_TRIPLEX, cv::FONT_HERSHEY_SCRIPT_SIMPLEX};
  const int font = kFonts[rng.Int(5)];
  const int banner_y = rng.Int(h / 3, std::max(h / 3, h / 2));
  const int banner_h = std::max(10, h / 5);
  if (rng.Bernoulli(0.6)) cv::rectangle(g, cv::Rect(0, banner_y, w, banner_h), cv::Scalar(ink), -1);
  const bool on_banner = g.at<std::uint8_t>(std::min(h - 1, banner_y + 1), 0) == ink;
  FitText(g, brand, font, cv::Rect(w / 12, banner_y, w - w / 6, banner_h), on_banner ? bg : ink, rng.Int(2, 3));
  // Small print below.
  const int lines = rng.Int(2, 5);
  const int line_h = std::max(8, (h - banner_y - banner_h) / (lines + 1));
  for (int i = 0; i < lines; ++i) {
    const int y = banner_y + banner_h + 4 + i * line_h;
    if (y + line_h > h) break;
    std::string text = RandomWord(rng, 1, 3) + " " + RandomWord(rng, 1, 3) + " " + std::to_string(rng.Int(1, 999));
    FitText(g, text, cv::FONT_HERSHEY_SIMPLEX, cv::Rect(w / 10, y, w - w / 5, line_h - 2), ink, 1);
  }
}

/// A barcode, on a third of the panels that are large enough.
void DrawBarcode(cv::Mat& g, Rng& rng) {
  const int w = g.cols, h = g.rows;
  if (rng.Bernoulli(0.35) && w > 60 && h > 60) {
    const int bw = w / 3, bh = h / 6, x0 = rng.Int(2, w - bw - 2), y0 = rng.Int(2, h - bh - 2);
    cv::rectangle(g, cv::Rect(x0 - 2, y0 - 2, bw + 4, bh + 4), cv::Scalar(255), -1);
    for (int x = x0; x < x0 + bw;) {
      const int bar = rng.Int(1, 3);
      if (rng.Bernoulli(0.5)) cv::rectangle(g, cv::Rect(x, y0, bar, bh), cv::Scalar(0), -1);
      x += bar;
    }
  }
}

/// Fills a grey panel with a feature-rich print.
void DrawPanel(cv::Mat& g, Rng& rng, const std::string& brand, bool with_text) {
  const int w = g.cols, h = g.rows;
  const int bg = rng.Bernoulli(0.7) ? rng.Int(160, 235) : rng.Int(25, 80);
  g.setTo(cv::Scalar(bg));
  const int pattern_level = Contrast(rng, bg) / 2 + bg / 2;  // softer than the text
  DrawPattern(g, rng, pattern_level);
  if (!with_text || w < 24 || h < 24) return;
  DrawIllustration(g, rng, bg);
  const int ink = Contrast(rng, bg);
  DrawLogo(g, rng, brand, bg, ink);
  DrawBrand(g, rng, brand, bg, ink);
  DrawBarcode(g, rng);
}

/// Concentric rings (symmetric about the centre): lids, and prints of symmetric classes.
void DrawRings(cv::Mat& g, Rng& rng) {
  const int bg = rng.Int(120, 230);
  g.setTo(cv::Scalar(bg));
  const cv::Point c(g.cols / 2, g.rows / 2);
  for (int r = g.cols / 2; r > 2; r -= rng.Int(3, 9))
    cv::circle(g, c, r, cv::Scalar(rng.Int(20, 250)), rng.Int(1, 3), cv::LINE_AA);
}

/// Replaces g by a version with `fold`-fold rotational symmetry about its centre (2 or 4;
/// 4 needs a square): the top-left block is repeated, rotated; an odd middle row/column is
/// set to the background, which is symmetric too.
void MakeRotationallySymmetric(cv::Mat& g, int fold) {
  const int w = g.cols, h = g.rows;
  const std::uint8_t bg = g.at<std::uint8_t>(0, 0);
  cv::Mat out(h, w, CV_8UC1, cv::Scalar(bg));
  if (fold == 2) {
    const cv::Mat q = g(cv::Rect(0, 0, w, h / 2)).clone();
    q.copyTo(out(cv::Rect(0, 0, w, h / 2)));
    cv::Mat r;
    cv::rotate(q, r, cv::ROTATE_180);
    r.copyTo(out(cv::Rect(0, h - h / 2, w, h / 2)));
  } else {
    const int n = w / 2;
    const cv::Mat q = g(cv::Rect(0, 0, n, n)).clone();
    cv::Mat r90, r180, r270;
    cv::rotate(q, r90, cv::ROTATE_90_CLOCKWISE);
    cv::rotate(q, r180, cv::ROTATE_180);
    cv::rotate(q, r270, cv::ROTATE_90_COUNTERCLOCKWISE);
    q.copyTo(out(cv::Rect(0, 0, n, n)));
    r90.copyTo(out(cv::Rect(w - n, 0, n, n)));
    r180.copyTo(out(cv::Rect(w - n, h - n, n, n)));
    r270.copyTo(out(cv::Rect(0, h - n, n, n)));
  }
  g = out;
}

cv::Rect RectOf(const Face& f) { return {f.x_px, f.y_px, f.width_px, f.height_px}; }

}  // namespace

Colouring ColouringFor(const char* name) {
  struct Named {
    const char* name;
    double r, g, b, saturation;
  };
  static const Named kColours[] = {{"red", 1, 0, 0, 150},      {"green", 0, 1, 0, 120},     {"blue", 0, 0, 1, 150},
                                   {"yellow", 1, 1, 0, 110},   {"orange", 1, 0.5, 0, 130},  {"purple", 0.6, 0, 1, 140},
                                   {"brown", 0.6, 0.3, 0, 90}, {"cyan", 0, 1, 1, 110},      {"pink", 1, 0.3, 0.6, 120},
                                   {"teal", 0, 0.6, 0.5, 110}, {"black", 0, 0, 0, 0},       {"white", 1, 1, 1, 0},
                                   {"grey", 0.5, 0.5, 0.5, 0}, {"olive", 0.5, 0.5, 0, 100}, {"navy", 0, 0, 0.5, 130},
                                   {"magenta", 1, 0, 1, 140},  {"lime", 0.6, 1, 0, 110},    {"gold", 1, 0.8, 0.2, 100}};
  Colouring c;
  for (const Named& n : kColours) {
    if (std::strcmp(n.name, name) != 0) continue;
    const double l = kLuma[0] * n.r + kLuma[1] * n.g + kLuma[2] * n.b;
    double v[3] = {n.r - l, n.g - l, n.b - l};
    const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (norm < 1e-9) return c;
    for (int i = 0; i < 3; ++i) c.chroma[i] = v[i] / norm;
    c.saturation = n.saturation;
    return c;
  }
  return c;
}

ImageU8 DrawAtlas(const ObjectClass& oc, std::uint64_t print_seed, const Colouring& colouring) {
  cv::Mat grey(oc.texture_height_px, oc.texture_width_px, CV_8UC1, cv::Scalar(128));
  Rng rng(print_seed);
  const std::string brand = RandomWord(rng, 2, 3);
  const auto& sym = oc.shape.symmetry;
  if (oc.kind == ShapeKind::kBox) {
    // Faces in order px, nx, py, ny, pz, nz; symmetric classes repeat prints so that the
    // symmetry about z holds for the appearance, not only the shape.
    std::vector<cv::Mat> panels(6);
    for (int i = 0; i < 6; ++i) {
      panels[static_cast<std::size_t>(i)] = grey(RectOf(oc.faces[static_cast<std::size_t>(i)]));
      Rng face_rng(DeriveSeed(print_seed, oc.faces[static_cast<std::size_t>(i)].name));
      DrawPanel(panels[static_cast<std::size_t>(i)], face_rng, brand, true);
    }
    if (sym.kind == estimation::Symmetry::Kind::kDiscreteZ) {
      panels[0].copyTo(panels[1]);  // nx = px
      panels[2].copyTo(panels[3]);  // ny = py
      if (sym.order == 4) {
        panels[0].copyTo(panels[2]);
        panels[0].copyTo(panels[3]);
      }
      for (int i = 4; i < 6; ++i) {
        cv::Mat top = panels[static_cast<std::size_t>(i)].clone();
        MakeRotationallySymmetric(top, sym.order == 4 ? 4 : 2);
        top.copyTo(panels[static_cast<std::size_t>(i)]);
      }
    }
  } else {
    cv::Mat side = grey(RectOf(oc.faces[0]));
    Rng side_rng(DeriveSeed(print_seed, "side"));
    if (sym.kind == estimation::Symmetry::Kind::kContinuousZ) {
      // Horizontal bands only: every column the same.
      cv::Mat column(side.rows, 1, CV_8UC1);
      for (int y = 0; y < side.rows;) {
        const int band = side_rng.Int(2, 12);
        column.rowRange(y, std::min(side.rows, y + band)).setTo(cv::Scalar(side_rng.Int(20, 240)));
        y += band;
      }
      cv::repeat(column, 1, side.cols, side);
    } else if (sym.kind == estimation::Symmetry::Kind::kDiscreteZ) {
      const int tile_w = side.cols / sym.order;
      cv::Mat tile = side(cv::Rect(0, 0, tile_w, side.rows));
      DrawPanel(tile, side_rng, brand, true);
      for (int k = 1; k < sym.order; ++k) tile.copyTo(side(cv::Rect(k * tile_w, 0, tile_w, side.rows)));
    } else {
      // A label all round: a panel (logo, brand, small print) per ~8 cm of circumference, so
      // that every view of the can shows some of it.
      const int panels = std::max(1, static_cast<int>(std::lround(side.cols / (0.08 * oc.px_per_m))));
      const int panel_w = side.cols / panels;
      for (int k = 0; k < panels; ++k) {
        cv::Mat panel = side(cv::Rect(k * panel_w, 0, k + 1 == panels ? side.cols - k * panel_w : panel_w, side.rows));
        Rng panel_rng(DeriveSeed(print_seed, "side" + std::to_string(k)));
        DrawPanel(panel, panel_rng, brand, true);
      }
    }
    for (int cap = 1; cap <= 2; ++cap) {
      cv::Mat panel = grey(RectOf(oc.faces[static_cast<std::size_t>(cap)]));
      Rng cap_rng(DeriveSeed(print_seed, oc.faces[static_cast<std::size_t>(cap)].name));
      DrawRings(panel, cap_rng);
      if (sym.kind == estimation::Symmetry::Kind::kNone && cap == 1 && panel.cols >= 40) {
        cv::Mat inner = panel(cv::Rect(panel.cols / 4, panel.rows / 3, panel.cols / 2, panel.rows / 3));
        FitText(inner, brand, cv::FONT_HERSHEY_DUPLEX, cv::Rect(0, 0, inner.cols, inner.rows), 10, 2);
      }
    }
  }
  ImageU8 rgb(oc.texture_width_px, oc.texture_height_px, 3);
  for (int y = 0; y < grey.rows; ++y) {
    for (int x = 0; x < grey.cols; ++x) {
      const double l = grey.at<std::uint8_t>(y, x);
      double s = colouring.saturation;
      for (int i = 0; i < 3; ++i) {
        const double c = colouring.chroma[i];
        if (c > 1e-9) s = std::min(s, (255.0 - l) / c);
        if (c < -1e-9) s = std::min(s, l / -c);
      }
      for (int i = 0; i < 3; ++i)
        rgb.at(x, y, i) = static_cast<std::uint8_t>(std::clamp(std::lround(l + s * colouring.chroma[i]), 0L, 255L));
    }
  }
  return rgb;
}

std::vector<Feature> ExtractFeatures(const ObjectClass& oc, const ImageU8& atlas, int max_per_face) {
  cv::Mat grey(atlas.height, atlas.width, CV_8UC1);
  for (int y = 0; y < atlas.height; ++y)
    for (int x = 0; x < atlas.width; ++x)
      grey.at<std::uint8_t>(y, x) = GreyOf(atlas.at(x, y, 0), atlas.at(x, y, 1), atlas.at(x, y, 2));
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  std::vector<Feature> features;
  for (std::size_t fi = 0; fi < oc.faces.size(); ++fi) {
    const Face& face = oc.faces[fi];
    cv::Mat panel = grey(RectOf(face));
    // A revolved side wraps around: detect on a copy extended on both sides, keep the
    // keypoints whose centre lies on the original.
    const bool wraps = oc.kind != ShapeKind::kBox && face.name == "side";
    const int pad = wraps ? std::min(40, panel.cols) : 0;
    cv::Mat image = panel;
    if (wraps) cv::copyMakeBorder(panel, image, 0, 0, pad, pad, cv::BORDER_WRAP);
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat descriptors;
    sift->detectAndCompute(image, cv::noArray(), keypoints, descriptors);
    struct Candidate {
      cv::KeyPoint kp;
      int row;
    };
    std::vector<Candidate> kept;
    for (int i = 0; i < static_cast<int>(keypoints.size()); ++i) {
      cv::KeyPoint kp = keypoints[static_cast<std::size_t>(i)];
      kp.pt.x -= static_cast<float>(pad);
      if (kp.pt.x < 0 || kp.pt.x >= panel.cols) continue;
      kept.push_back({kp, i});
    }
    // Deterministic whatever order OpenCV's threads produced: strongest first, then by place.
    const auto by_place = [](const Candidate& a, const Candidate& b) {
      return std::tie(a.kp.pt.y, a.kp.pt.x, a.kp.size, a.kp.angle, a.kp.response) <
             std::tie(b.kp.pt.y, b.kp.pt.x, b.kp.size, b.kp.angle, b.kp.response);
    };
    if (max_per_face > 0 && static_cast<int>(kept.size()) > max_per_face) {
      std::sort(kept.begin(), kept.end(), [&](const Candidate& a, const Candidate& b) {
        if (a.kp.response != b.kp.response) return a.kp.response > b.kp.response;
        return by_place(a, b);
      });
      kept.resize(static_cast<std::size_t>(max_per_face));
    }
    std::sort(kept.begin(), kept.end(), by_place);
    for (const Candidate& c : kept) {
      const double s = (c.kp.pt.x + 0.5) / face.width_px, t = (c.kp.pt.y + 0.5) / face.height_px;
      const auto surface = FaceToSurface(oc, static_cast<int>(fi), s, t);
      if (!surface) continue;
      Feature f;
      f.face = static_cast<std::uint16_t>(fi);
      f.u_px = static_cast<float>(face.x_px + c.kp.pt.x);
      f.v_px = static_cast<float>(face.y_px + c.kp.pt.y);
      f.p_object_m = surface->p_object_m.cast<float>();
      f.n_object = surface->n_object.cast<float>();
      f.size_px = c.kp.size;
      f.angle_deg = c.kp.angle;
      f.response = c.kp.response;
      f.octave = c.kp.octave;
      const float* d = descriptors.ptr<float>(c.row);
      for (int k = 0; k < 128; ++k)
        f.descriptor[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(std::clamp(std::lround(d[k]), 0L, 255L));
      features.push_back(f);
    }
  }
  return features;
}

ImageU8 DrawTableTexture(std::uint64_t seed, int width_px, int height_px) {
  Rng rng(seed);
  ImageU8 image(width_px, height_px, 3);
  const double base[3] = {150, 105, 65};
  std::vector<double> phase(static_cast<std::size_t>(height_px)), freq(8), amp(8);
  for (int k = 0; k < 8; ++k) {
    freq[static_cast<std::size_t>(k)] = rng.Uniform(0.01, 0.2);
    amp[static_cast<std::size_t>(k)] = rng.Uniform(2, 14);
  }
  for (int y = 0; y < height_px; ++y) phase[static_cast<std::size_t>(y)] = rng.Uniform(0, 6.283);
  for (int y = 0; y < height_px; ++y) {
    for (int x = 0; x < width_px; ++x) {
      double v = 0;
      for (int k = 0; k < 8; ++k)
        v += amp[static_cast<std::size_t>(k)] *
             std::sin(freq[static_cast<std::size_t>(k)] * (y + 8 * std::sin(x * 0.013 + k)) +
                      phase[static_cast<std::size_t>(k)]);
      v += 6 * std::sin(x * 0.9 + phase[static_cast<std::size_t>(y)]) * std::sin(y * 0.05);
      for (int i = 0; i < 3; ++i)
        image.at(x, y, i) = static_cast<std::uint8_t>(std::clamp(base[i] + v * (1.0 - 0.2 * i), 0.0, 255.0));
    }
  }
  return image;
}

}  // namespace nextview::sim::detail

namespace nextview::sim {

void WritePng(const std::filesystem::path& path, const ImageU8& image) {
  cv::Mat mat(image.height, image.width, image.channels == 3 ? CV_8UC3 : CV_8UC1,
              const_cast<std::uint8_t*>(image.data.data()));
  cv::Mat bgr;
  if (image.channels == 3)
    cv::cvtColor(mat, bgr, cv::COLOR_RGB2BGR);
  else
    bgr = mat;
  if (!cv::imwrite(path.string(), bgr, {cv::IMWRITE_PNG_COMPRESSION, 3}))
    throw DatabaseError(path.string() + ": cannot write PNG");
}

ImageU8 ReadPng(const std::filesystem::path& path) {
  const cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) throw DatabaseError(path.string() + ": cannot read PNG (missing or corrupt)");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  ImageU8 image(rgb.cols, rgb.rows, 3);
  for (int y = 0; y < rgb.rows; ++y) std::memcpy(&image.at(0, y), rgb.ptr(y), static_cast<std::size_t>(rgb.cols) * 3);
  return image;
}

}  // namespace nextview::sim
