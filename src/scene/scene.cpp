#include "scene/scene.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

namespace floc {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

namespace {

// ---------------------------------------------------------------------------------------
// The key table. Each key knows how to read itself from a TOML node into a Scene, how to
// write its current value back (for run.json and `floc keys`), and what it allows.

struct Key {
  std::string name;     // "model.noise"
  std::string allowed;  // human-readable range, "0 <= model.noise"
  std::string doc;
  // Returns "" on success, else what was wrong with the value ("must be an integer").
  std::function<std::string(const toml::node&, Scene&)> read;
  std::function<void(const Scene&, toml::table&, const std::string&)> write;
};

// Inserts `value` at a dotted path, creating tables on the way.
template <class T>
void put(toml::table& root, const std::string& dotted, T&& value) {
  toml::table* t = &root;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t dot = dotted.find('.', begin);
    const std::string part = dotted.substr(begin, dot - begin);
    if (dot == std::string::npos) {
      t->insert_or_assign(part, std::forward<T>(value));
      return;
    }
    auto [it, inserted] = t->emplace<toml::table>(part);
    t = it->second.as_table();
    if (!t)  // e.g. `model = 3` in the scene and --set model.box=40
      throw SceneError("'" + dotted.substr(0, dot) +
                       "' is a value in the scene, not a table of keys");
    begin = dot + 1;
  }
}

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(15);
  s << v;
  return s.str();
}

std::string range_text(const std::string& name, double lo, double hi, bool lo_open, bool hi_open) {
  const std::string leaf = name.substr(name.find('.') + 1);
  std::string s;
  if (std::isfinite(lo)) s += format_number(lo) + (lo_open ? " < " : " <= ");
  s += leaf;
  if (std::isfinite(hi)) s += std::string(hi_open ? " < " : " <= ") + format_number(hi);
  return s;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// A number node's value; integers beyond 2^53 rounded (toml++'s value<double>() refuses them).
double number(const toml::node& n) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return n.as_floating_point()->get();
}

Key real(std::string name, std::function<double&(Scene&)> ref, double lo, double hi, bool lo_open,
         bool hi_open, std::string doc) {
  Key k;
  k.allowed = range_text(name, lo, hi, lo_open, hi_open);
  k.doc = std::move(doc);
  k.read = [=](const toml::node& n, Scene& s) -> std::string {
    if (!n.is_number()) return "must be a number";
    const double v = number(n);
    const bool ok =
        std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    if (!ok) return "is out of range";
    ref(s) = v;
    return "";
  };
  k.write = [ref](const Scene& s, toml::table& t, const std::string& key) {
    put(t, key, ref(const_cast<Scene&>(s)));
  };
  k.name = std::move(name);
  return k;
}

Key integer(std::string name, std::function<std::int64_t(const Scene&)> get,
            std::function<void(Scene&, std::int64_t)> set, std::int64_t lo, std::int64_t hi,
            std::string doc) {
  Key k;
  k.allowed = format_number(static_cast<double>(lo)) + " <= " + name.substr(name.find('.') + 1) +
              (hi < std::numeric_limits<std::int64_t>::max()
                   ? " <= " + format_number(static_cast<double>(hi))
                   : "");
  k.doc = std::move(doc);
  k.read = [=](const toml::node& n, Scene& s) -> std::string {
    if (!n.is_integer()) return "must be an integer";
    const std::int64_t v = n.value<std::int64_t>().value();
    if (v < lo || v > hi) return "is out of range";
    set(s, v);
    return "";
  };
  k.write = [get](const Scene& s, toml::table& t, const std::string& key) { put(t, key, get(s)); };
  k.name = std::move(name);
  return k;
}

Key int_key(std::string name, std::function<int&(Scene&)> ref, int lo, int hi, std::string doc) {
  return integer(
      std::move(name), [ref](const Scene& s) { return std::int64_t{ref(const_cast<Scene&>(s))}; },
      [ref](Scene& s, std::int64_t v) { ref(s) = static_cast<int>(v); }, lo, hi, std::move(doc));
}

Key boolean(std::string name, std::function<bool&(Scene&)> ref, std::string doc) {
  Key k;
  k.allowed = "true or false";
  k.doc = std::move(doc);
  k.read = [ref](const toml::node& n, Scene& s) -> std::string {
    if (!n.is_boolean()) return "must be true or false";
    ref(s) = n.value<bool>().value();
    return "";
  };
  k.write = [ref](const Scene& s, toml::table& t, const std::string& key) {
    put(t, key, ref(const_cast<Scene&>(s)));
  };
  k.name = std::move(name);
  return k;
}

template <class E>
Key choice(std::string name, std::function<E&(Scene&)> ref,
           std::vector<std::pair<std::string, E>> options, std::string doc) {
  Key k;
  for (std::size_t i = 0; i < options.size(); ++i)
    k.allowed += (i ? ", " : "") + ("\"" + options[i].first + "\"");
  k.allowed = "one of " + k.allowed;
  k.doc = std::move(doc);
  k.read = [ref, options](const toml::node& n, Scene& s) -> std::string {
    if (!n.is_string()) return "must be a string";
    const std::string v = n.value<std::string>().value();
    for (const auto& [label, value] : options)
      if (label == v) {
        ref(s) = value;
        return "";
      }
    return "is not allowed";
  };
  k.write = [ref, options](const Scene& s, toml::table& t, const std::string& key) {
    for (const auto& [label, value] : options)
      if (value == ref(const_cast<Scene&>(s))) put(t, key, label);
  };
  k.name = std::move(name);
  return k;
}

Key text(std::string name, std::function<std::string&(Scene&)> ref, std::string allowed,
         std::function<bool(const std::string&)> check, std::string doc) {
  Key k;
  k.allowed = std::move(allowed);
  k.doc = std::move(doc);
  k.read = [ref, check](const toml::node& n, Scene& s) -> std::string {
    if (!n.is_string()) return "must be a string";
    const std::string v = n.value<std::string>().value();
    if (!check(v)) return "is not allowed";
    ref(s) = v;
    return "";
  };
  k.write = [ref](const Scene& s, toml::table& t, const std::string& key) {
    put(t, key, ref(const_cast<Scene&>(s)));
  };
  k.name = std::move(name);
  return k;
}

// [r, g, b] with each in [0, 1] into `out`; "" or what was wrong.
std::string read_rgb(const toml::node& n, std::array<float, 3>& out) {
  const toml::array* a = n.as_array();
  if (!a || a->size() != 3) return "must be an array of 3 numbers";
  std::array<float, 3> c{};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto v = (*a)[i].value<double>();
    if (!v || !(*v >= 0 && *v <= 1)) return "is out of range";
    c[i] = static_cast<float>(*v);
  }
  out = c;
  return "";
}

// Each float as the double of its shortest decimal (0.95, not 0.949999988079071), which reads
// back to the same float.
toml::array rgb_array(const std::array<float, 3>& c) {
  auto as_written = [](float f) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, f);
    return std::strtod(std::string(buf, r.ptr).c_str(), nullptr);
  };
  return toml::array{as_written(c[0]), as_written(c[1]), as_written(c[2])};
}

constexpr const char* kRgbAllowed = "[r, g, b] with 0 <= r, g, b <= 1";

Key color(std::string name, std::function<std::array<float, 3>&(Scene&)> ref, std::string doc) {
  Key k;
  k.allowed = kRgbAllowed;
  k.doc = std::move(doc);
  k.read = [ref](const toml::node& n, Scene& s) { return read_rgb(n, ref(s)); };
  k.write = [ref](const Scene& s, toml::table& t, const std::string& key) {
    put(t, key, rgb_array(ref(const_cast<Scene&>(s))));
  };
  k.name = std::move(name);
  return k;
}

// A colour that may be left to render.theme: [r, g, b], or "theme" (the default).
Key themed_color(std::string name, std::function<ThemedRgb&(Scene&)> ref, std::string doc) {
  Key k;
  k.name = std::move(name);
  k.allowed = std::string(kRgbAllowed) + ", or \"theme\" (render.theme's)";
  k.doc = std::move(doc);
  k.read = [ref](const toml::node& n, Scene& s) -> std::string {
    if (const auto* word = n.as_string()) {
      if (word->get() != "theme") return "is not a colour";
      ref(s).reset();
      return "";
    }
    std::array<float, 3> c{};
    const std::string error = read_rgb(n, c);
    if (error.empty()) ref(s) = c;
    return error;
  };
  k.write = [ref](const Scene& s, toml::table& t, const std::string& key) {
    const ThemedRgb& c = ref(const_cast<Scene&>(s));
    if (c)
      put(t, key, rgb_array(*c));
    else
      put(t, key, "theme");
  };
  return k;
}

// An overlay panel's fill: "theme", "none" or [r, g, b].
Key panel_fill(std::string name, std::function<PanelFill&(Scene&)> ref, std::string doc) {
  Key k;
  k.name = std::move(name);
  k.allowed = std::string("\"theme\", \"none\" or ") + kRgbAllowed;
  k.doc = std::move(doc);
  k.read = [ref](const toml::node& n, Scene& s) -> std::string {
    if (const auto* word = n.as_string()) {
      if (word->get() == "theme")
        ref(s) = {};
      else if (word->get() == "none")
        ref(s) = {PanelFill::Kind::kNone, {}};
      else
        return "is not allowed";
      return "";
    }
    std::array<float, 3> c{};
    const std::string error = read_rgb(n, c);
    if (error.empty()) ref(s) = {PanelFill::Kind::kColor, c};
    return error;
  };
  k.write = [ref](const Scene& s, toml::table& t, const std::string& key) {
    const PanelFill& f = ref(const_cast<Scene&>(s));
    if (f.kind == PanelFill::Kind::kColor)
      put(t, key, rgb_array(f.color));
    else
      put(t, key, f.kind == PanelFill::Kind::kNone ? "none" : "theme");
  };
  return k;
}

// render.color_range: "auto", "frame", "first" or [lo, hi] with lo < hi.
// render.color: a ColorMode by name, or "column:NAME" for a trajectory's own column.
Key color_mode(std::string name, std::string doc) {
  static const std::vector<std::pair<std::string, ColorMode>> kModes = {
      {"heading", ColorMode::kHeading},       {"palette", ColorMode::kPalette},
      {"speed", ColorMode::kSpeed},           {"z", ColorMode::kZ},
      {"neighbours", ColorMode::kNeighbours}, {"order", ColorMode::kLocalOrder},
      {"nearest", ColorMode::kNearest}};
  Key k;
  for (std::size_t i = 0; i < kModes.size(); ++i)
    k.allowed += (i ? ", " : "") + ("\"" + kModes[i].first + "\"");
  k.allowed = "one of " + k.allowed + ", or \"column:NAME\"";
  k.doc = std::move(doc);
  k.read = [](const toml::node& n, Scene& s) -> std::string {
    if (!n.is_string()) return "must be a string";
    const std::string v = n.value<std::string>().value();
    for (const auto& [label, mode] : kModes)
      if (label == v) {
        s.render.color_mode = mode;
        s.render.color_column.clear();
        return "";
      }
    const std::string prefix = "column:";
    if (v.rfind(prefix, 0) == 0) {
      const std::string column = v.substr(prefix.size());
      if (column.empty() || column.size() > 256 ||
          std::any_of(column.begin(), column.end(), [](unsigned char c) { return c <= ' '; }))
        return "names no column";
      s.render.color_mode = ColorMode::kColumn;
      s.render.color_column = column;
      return "";
    }
    return "is not allowed";
  };
  k.write = [](const Scene& s, toml::table& t, const std::string& key) {
    if (s.render.color_mode == ColorMode::kColumn) {
      put(t, key, "column:" + s.render.color_column);
      return;
    }
    for (const auto& [label, mode] : kModes)
      if (mode == s.render.color_mode) put(t, key, label);
  };
  k.name = std::move(name);
  return k;
}

Key color_range(std::string name, std::function<ColorRange&(Scene&)> ref, std::string doc) {
  Key k;
  k.name = std::move(name);
  k.allowed = "\"auto\", \"frame\", \"first\" or [lo, hi] with lo < hi";
  k.doc = std::move(doc);
  k.read = [ref](const toml::node& n, Scene& s) -> std::string {
    using Kind = ColorRange::Kind;
    if (const auto* word = n.as_string()) {
      const std::string w = word->get();
      if (w == "auto")
        ref(s) = {Kind::kAuto};
      else if (w == "frame")
        ref(s) = {Kind::kFrame};
      else if (w == "first")
        ref(s) = {Kind::kFirst};
      else
        return "is not allowed";
      return "";
    }
    const toml::array* a = n.as_array();
    if (!a || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
      return "must be a word or an array of 2 numbers";
    const double lo = number((*a)[0]), hi = number((*a)[1]);
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) return "is not allowed";
    ref(s) = {Kind::kFixed, lo, hi};
    return "";
  };
  k.write = [ref](const Scene& s, toml::table& t, const std::string& key) {
    const ColorRange& r = ref(const_cast<Scene&>(s));
    switch (r.kind) {
      case ColorRange::Kind::kFixed:
        put(t, key, toml::array{r.lo, r.hi});
        break;
      case ColorRange::Kind::kFrame:
        put(t, key, "frame");
        break;
      case ColorRange::Kind::kFirst:
        put(t, key, "first");
        break;
      case ColorRange::Kind::kAuto:
        put(t, key, "auto");
        break;
    }
  };
  return k;
}

// [[overlay.labels]]: tables of text and any of from, to (s), corner, agent.
Key overlay_labels(std::string name, std::function<std::vector<OverlayLabel>&(Scene&)> ref,
                   std::vector<std::pair<std::string, Corner>> corners, std::string doc) {
  Key k;
  k.name = std::move(name);
  k.allowed =
      "[[overlay.labels]] tables, each with text (1..200 printable ASCII characters) and any of "
      "from and to (simulated s, from < to), corner (top-left, top-right, bottom-left, "
      "bottom-right) or agent (an agent's index, to pin the text to it)";
  k.doc = std::move(doc);
  k.read = [ref, corners](const toml::node& n, Scene& s) -> std::string {
    const toml::array* list = n.as_array();
    if (!list) return "must be an array of tables";
    if (list->size() > 64) return "has more than 64 labels";
    std::vector<OverlayLabel> labels;
    for (const toml::node& item : *list) {
      const toml::table* t = item.as_table();
      const std::string which = "label " + std::to_string(labels.size() + 1);
      if (!t) return "has a " + which + " that is not a table";
      OverlayLabel label;
      bool has_text = false, has_corner = false;
      for (const auto& [field, value] : *t) {
        const std::string f(field.str());
        if (f == "text") {
          if (!value.is_string()) return "has a " + which + " whose text is not a string";
          label.text = value.value<std::string>().value();
          if (label.text.empty() || label.text.size() > 200 ||
              std::any_of(label.text.begin(), label.text.end(),
                          [](unsigned char c) { return c < ' ' || c > '~'; }))
            return "has a " + which + " whose text is not 1..200 printable ASCII characters";
          has_text = true;
        } else if (f == "from" || f == "to") {
          if (!value.is_number()) return "has a " + which + " whose " + f + " is not a number";
          const double v = number(value);
          if (!(v >= 0) || std::isnan(v)) return "has a " + which + " whose " + f + " is < 0";
          (f == "from" ? label.from : label.to) = v;
        } else if (f == "corner") {
          const std::string c = value.is_string() ? value.value<std::string>().value() : "";
          const auto at = std::find_if(corners.begin(), corners.end(),
                                       [&](const auto& x) { return x.first == c; });
          if (at == corners.end()) return "has a " + which + " whose corner is not allowed";
          label.corner = at->second;
          has_corner = true;
        } else if (f == "agent") {
          if (!value.is_integer()) return "has a " + which + " whose agent is not an integer";
          const std::int64_t a = value.value<std::int64_t>().value();
          if (a < 0 || a > 100000000) return "has a " + which + " whose agent is < 0";
          label.agent = static_cast<int>(a);
        } else {
          return "has a " + which + " with an unknown value '" + f + "'";
        }
      }
      if (!has_text) return "has a " + which + " without a text";
      if (has_corner && label.agent >= 0)
        return "has a " + which + " with both a corner and an agent (one place each)";
      if (!(label.from < label.to)) return "has a " + which + " whose from is not before its to";
      labels.push_back(std::move(label));
    }
    ref(s) = std::move(labels);
    return "";
  };
  k.write = [ref, corners](const Scene& s, toml::table& t, const std::string& key) {
    toml::array list;
    for (const OverlayLabel& l : ref(const_cast<Scene&>(s))) {
      toml::table row;
      row.insert("text", l.text);
      if (l.from > 0) row.insert("from", l.from);
      if (l.to < 1e300) row.insert("to", l.to);
      if (l.agent >= 0) {
        row.insert("agent", static_cast<std::int64_t>(l.agent));
      } else {
        for (const auto& [label, corner] : corners)
          if (corner == l.corner) row.insert("corner", label);
      }
      list.push_back(std::move(row));
    }
    put(t, key, std::move(list));
  };
  return k;
}

// [[camera.keys]]: tables of time and any of azimuth, elevation, distance, fov, ortho, target.
Key camera_keys(std::string name, std::function<std::vector<CameraKey>&(Scene&)> ref,
                std::string doc) {
  Key k;
  k.name = std::move(name);
  k.allowed =
      "[[camera.keys]] tables in time order, each with time (s) and any of azimuth (degrees), "
      "elevation (-90..90), distance (0.5..100, units of L), fov (1..120), ortho (0..1), "
      "target ([x, y, z] m)";
  k.doc = std::move(doc);
  k.read = [ref](const toml::node& n, Scene& s) -> std::string {
    const toml::array* list = n.as_array();
    if (!list) return "must be an array of tables";
    std::vector<CameraKey> keys;
    for (const toml::node& item : *list) {
      const toml::table* t = item.as_table();
      const std::string which = "key " + std::to_string(keys.size() + 1);
      if (!t) return "has a " + which + " that is not a table";
      CameraKey key;
      bool timed = false;
      for (const auto& [field, value] : *t) {
        const std::string f(field.str());
        if (f == "target") {
          const toml::array* a = value.as_array();
          if (!a || a->size() != 3) return "has a " + which + " whose target is not [x, y, z]";
          std::array<double, 3> p{};
          for (std::size_t c = 0; c < 3; ++c) {
            if (!(*a)[c].is_number()) return "has a " + which + " whose target is not [x, y, z]";
            p[c] = number((*a)[c]);
            if (!std::isfinite(p[c])) return "has a " + which + " whose target is not finite";
          }
          key.target = p;
          continue;
        }
        struct Field {
          const char* name;
          double lo, hi;
          std::optional<double> CameraKey::*member;
        };
        static const Field fields[] = {{"azimuth", -1e6, 1e6, &CameraKey::azimuth},
                                       {"elevation", -90, 90, &CameraKey::elevation},
                                       {"distance", 0.5, 100, &CameraKey::distance},
                                       {"fov", 1, 120, &CameraKey::fov},
                                       {"ortho", 0, 1, &CameraKey::ortho}};
        if (f != "time" && std::none_of(std::begin(fields), std::end(fields),
                                        [&](const Field& x) { return f == x.name; }))
          return "has a " + which + " with an unknown value '" + f + "'";
        if (!value.is_number()) return "has a " + which + " whose " + f + " is not a number";
        const double v = number(value);
        if (f == "time") {
          if (!(v >= 0) || !std::isfinite(v)) return "has a " + which + " at time < 0";
          key.time = v;
          timed = true;
          continue;
        }
        for (const Field& x : fields)
          if (f == x.name) {
            if (!(v >= x.lo && v <= x.hi))
              return "has a " + which + " whose " + f + " = " + format_number(v) +
                     " is out of range";
            key.*(x.member) = v;
          }
      }
      if (!timed) return "has a " + which + " without a time";
      if (!keys.empty() && !(key.time > keys.back().time))
        return "has a " + which + " at time " + format_number(key.time) +
               " that is not after the key before it (keys go in time order)";
      keys.push_back(key);
    }
    ref(s) = std::move(keys);
    return "";
  };
  k.write = [ref](const Scene& s, toml::table& t, const std::string& key) {
    toml::array list;
    for (const CameraKey& c : ref(const_cast<Scene&>(s))) {
      toml::table entry{{"time", c.time}};
      auto add = [&](const char* f, const std::optional<double>& v) {
        if (v) entry.insert(f, *v);
      };
      add("azimuth", c.azimuth);
      add("elevation", c.elevation);
      add("distance", c.distance);
      add("fov", c.fov);
      add("ortho", c.ortho);
      if (c.target)
        entry.insert("target", toml::array{(*c.target)[0], (*c.target)[1], (*c.target)[2]});
      list.push_back(std::move(entry));
    }
    put(t, key, std::move(list));
  };
  return k;
}

// render.highlight: [i, j, ...] (agent indices) or "random:K".
Key highlight_key(std::string name, std::function<Highlight&(Scene&)> ref, std::string doc) {
  Key k;
  k.name = std::move(name);
  k.allowed = "[] (none), [i, j, ...] (agents 0 to N-1), or \"random:K\" (K agents by start.seed)";
  k.doc = std::move(doc);
  k.read = [ref](const toml::node& n, Scene& s) -> std::string {
    if (const auto* word = n.as_string()) {
      const std::string w = word->get();
      std::int64_t count = 0;
      const std::string digits = w.rfind("random:", 0) == 0 ? w.substr(7) : "";
      const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), count);
      if (digits.empty() || r.ec != std::errc() || r.ptr != digits.data() + digits.size() ||
          count < 1 || count > 100000000)
        return "is not allowed";
      ref(s) = {{}, static_cast<int>(count)};
      return "";
    }
    const toml::array* a = n.as_array();
    if (!a) return "is not allowed";
    Highlight h;
    for (const toml::node& v : *a) {
      const auto id = v.value<std::int64_t>();
      if (!v.is_integer() || !id || *id < 0 || *id > 100000000)
        return "has an entry that is not an agent index";
      h.ids.push_back(static_cast<int>(*id));
    }
    std::sort(h.ids.begin(), h.ids.end());
    h.ids.erase(std::unique(h.ids.begin(), h.ids.end()), h.ids.end());
    ref(s) = std::move(h);
    return "";
  };
  k.write = [ref](const Scene& s, toml::table& t, const std::string& key) {
    const Highlight& h = ref(const_cast<Scene&>(s));
    if (h.random > 0) {
      put(t, key, "random:" + std::to_string(h.random));
      return;
    }
    toml::array ids;
    for (int i : h.ids) ids.push_back(static_cast<std::int64_t>(i));
    put(t, key, std::move(ids));
  };
  return k;
}

// An array of [x, y, z] numbers (start.positions, start.velocities); [] = none.
Key vectors(std::string name, std::function<std::vector<std::array<double, 3>>&(Scene&)> ref,
            std::string doc) {
  Key k;
  k.allowed = "[] or [[x, y, z], ...], one per agent";
  k.doc = std::move(doc);
  k.read = [ref](const toml::node& n, Scene& s) -> std::string {
    const toml::array* a = n.as_array();
    if (!a) return "must be an array of [x, y, z] arrays";
    std::vector<std::array<double, 3>> out;
    out.reserve(a->size());
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::array* v = (*a)[i].as_array();
      if (!v || v->size() != 3 || !(*v)[0].is_number() || !(*v)[1].is_number() ||
          !(*v)[2].is_number())
        return "has entry " + std::to_string(i + 1) + " that is not [x, y, z] of 3 numbers";
      out.push_back({number((*v)[0]), number((*v)[1]), number((*v)[2])});
    }
    ref(s) = std::move(out);
    return "";
  };
  k.write = [ref](const Scene& s, toml::table& t, const std::string& key) {
    toml::array list;
    for (const auto& v : ref(const_cast<Scene&>(s))) list.push_back(toml::array{v[0], v[1], v[2]});
    put(t, key, std::move(list));
  };
  k.name = std::move(name);
  return k;
}

bool is_file_name(const std::string& v) {
  return v.find('/') == std::string::npos && v != "." && v != "..";
}

const std::vector<Key>& keys() {
  static const std::vector<Key> table = [] {
    std::vector<Key> k;
    using S = Scene;
    // model
    k.push_back(int_key(
        "model.agents", [](S& s) -> int& { return s.sim.model.agents; }, 1, 10000000,
        "N, number of agents"));
    k.push_back(real(
        "model.box", [](S& s) -> double& { return s.sim.model.box; }, 0, kInf, true, false,
        "L, side of the periodic cube (m)"));
    k.push_back(real(
        "model.cutoff", [](S& s) -> double& { return s.sim.model.cutoff; }, 0, kInf, false, false,
        "R, repulsion acts while r < R (m); 0 = no cutoff"));
    k.push_back(real(
        "model.speed", [](S& s) -> double& { return s.sim.model.speed; }, 0, kInf, true, false,
        "v0, preferred speed (m/s)"));
    k.push_back(real(
        "model.relaxation_time", [](S& s) -> double& { return s.sim.model.relaxation_time; }, 0,
        kInf, true, false, "tau, speed relaxation time (s)"));
    k.push_back(real(
        "model.repulsion", [](S& s) -> double& { return s.sim.model.repulsion; }, 0, kInf, false,
        false, "c in F = c/r^2 (N m^2)"));
    k.push_back(real(
        "model.mass", [](S& s) -> double& { return s.sim.model.mass; }, 0, kInf, true, false,
        "m, agent mass (kg)"));
    k.push_back(real(
        "model.noise", [](S& s) -> double& { return s.sim.model.noise; }, 0, kInf, false, false,
        "xi, noise magnitude"));
    k.push_back(choice<NoiseConvention>(
        "model.noise_convention",
        [](S& s) -> NoiseConvention& { return s.sim.model.noise_convention; },
        {{"paper", NoiseConvention::kPaper}, {"wiener", NoiseConvention::kWiener}},
        "paper: force xi*sqrt(h) per evaluation of step h; wiener: velocity kick xi*sqrt(dt)"));
    k.push_back(real(
        "model.delay", [](S& s) -> double& { return s.sim.model.delay; }, 0, 10, false, false,
        "t_d, delay of every force, a whole multiple of dt (s)"));
    // integrator
    k.push_back(real(
        "integrator.dt", [](S& s) -> double& { return s.sim.integrator.dt; }, 0, 1, true, false,
        "time step (s)"));
    k.push_back(choice<Method>(
        "integrator.method", [](S& s) -> Method& { return s.sim.integrator.method; },
        {{"midpoint", Method::kMidpoint}, {"euler", Method::kEuler}},
        "explicit midpoint (the paper's) or forward Euler (Fig. 3)"));
    k.push_back(choice<Program>(
        "integrator.program", [](S& s) -> Program& { return s.sim.integrator.program; },
        {{"floc", Program::kModel}, {"fij-floc-2016", Program::kFijFloc2016}},
        "floc: the model as the paper writes it; fij-floc-2016: the authors' published update "
        "(second half-step from the midpoint, z moved by v_y, zero delay history at the start)"));
    // start
    k.push_back(choice<StartState>(
        "start.state", [](S& s) -> StartState& { return s.sim.start.state; },
        {{"disordered", StartState::kDisordered}, {"ordered", StartState::kOrdered}},
        "random headings, or one shared heading plus equilibration"));
    k.push_back(real(
        "start.equilibration", [](S& s) -> double& { return s.sim.start.equilibration; }, 0, 1e9,
        false, false, "ordered starts: noise-free run before t = 0 (s)"));
    k.push_back(integer(
        "start.seed", [](const S& s) { return static_cast<std::int64_t>(s.sim.start.seed); },
        [](S& s, std::int64_t v) { s.sim.start.seed = static_cast<std::uint64_t>(v); }, 0,
        std::numeric_limits<std::int64_t>::max(), "random seed"));
    k.push_back(real(
        "start.min_distance", [](S& s) -> double& { return s.sim.start.min_distance; }, 0, 2, false,
        false, "placement: no pair closer than this * L * N^(-1/3)"));
    k.push_back(vectors(
        "start.positions", [](S & s) -> auto& { return s.sim.start.positions; },
        "agents placed by hand (m), one [x, y, z] per agent, wrapped into the cube; [] = random "
        "placement (start.min_distance)"));
    k.push_back(vectors(
        "start.velocities", [](S & s) -> auto& { return s.sim.start.velocities; },
        "velocities by hand (m/s), one [x, y, z] per agent; [] = speed v0 along start.state's "
        "headings"));
    k.push_back(text(
        "start.from", [](S& s) -> std::string& { return s.start_from.path; },
        "a path to a checkpoint.floc or a trajectory file, or \"\"",
        [](const std::string&) { return true; },
        "start from the agents of a checkpoint, or of a trajectory state (start.from_time), "
        "instead of placing them (and of equilibrating: start.state, start.equilibration and "
        "start.min_distance are not used); t = 0 there, the scene's own model keys apply"));
    k.push_back(real(
        "start.from_time", [](S& s) -> double& { return s.start_from.time; }, -1, 1e12, false,
        false,
        "with start.from = a trajectory: the last state at or before this time (s); -1 = the "
        "last"));
    // run
    k.push_back(real(
        "run.duration", [](S& s) -> double& { return s.run.duration; }, 0, 1e12, false, false,
        "simulated time after t = 0 (s)"));
    k.push_back(int_key(
        "run.log_per_decade", [](S& s) -> int& { return s.run.log_per_decade; }, 1, 1000,
        "efficiency.tsv points per decade of time"));
    k.push_back(real(
        "run.checkpoint_minutes", [](S& s) -> double& { return s.run.checkpoint_minutes; }, 0, 1e6,
        false, false,
        "wall-clock minutes between checkpoints (DIR/checkpoint.floc; one is also written at the "
        "end and on SIGINT/SIGTERM); 0 = none at all"));
    // render: frames
    k.push_back(int_key(
        "render.width", [](S& s) -> int& { return s.render.width; }, 16, 8192,
        "frame width (pixels, even)"));
    k.push_back(int_key(
        "render.height", [](S& s) -> int& { return s.render.height; }, 16, 8192,
        "frame height (pixels, even)"));
    k.push_back(int_key(
        "render.fps", [](S& s) -> int& { return s.frames.fps; }, 1, 240,
        "movie frames per second"));
    k.push_back(int_key(
        "render.frames", [](S& s) -> int& { return s.frames.count; }, 1, 1000000,
        "number of frames"));
    k.push_back(choice<FrameSpacing>(
        "render.schedule", [](S& s) -> FrameSpacing& { return s.frames.spacing; },
        {{"linear", FrameSpacing::kLinear}, {"log", FrameSpacing::kLog}},
        "frame times evenly or geometrically spaced"));
    k.push_back(real(
        "render.start", [](S& s) -> double& { return s.frames.start; }, 0, 1e12, false, false,
        "time of the first frame (s); > 0 for log"));
    k.push_back(real(
        "render.end", [](S& s) -> double& { return s.frames.end; }, 0, 1e12, false, false,
        "time of the last frame (s); 0 = run.duration"));
    k.push_back(real(
        "render.trail", [](S& s) -> double& { return s.frames.trail; }, 0, 1000, false, false,
        "trail length (s of path behind each agent)"));
    k.push_back(int_key(
        "render.trail_samples", [](S& s) -> int& { return s.frames.trail_samples; }, 2, 4096,
        "samples per trail"));
    k.push_back(int_key(
        "render.msaa", [](S& s) -> int& { return s.frames.msaa; }, 0, 16,
        "multisample anti-aliasing samples; 1 = off, 0 = auto (4 on a GPU, 1 on "
        "llvmpipe, whose shaders anti-alias edges themselves)"));
    k.push_back(real(
        "render.trail_width", [](S& s) -> double& { return s.render.trail_width; }, 0, 64, true,
        false, "trail width (pixels at 1080p, scaled with height)"));
    k.push_back(real(
        "render.trail_tolerance", [](S& s) -> double& { return s.render.trail_tolerance; }, 0, 4,
        false, false,
        "trail level of detail: pieces merge while each dropped sample point stays within half "
        "this many pixels, in x and in y, of where the merged piece is at the sample's age (so "
        "path and fade both hold); 0 = draw every sample"));
    k.push_back(real(
        "render.head_size", [](S& s) -> double& { return s.render.head_size; }, 0, 0.5, false,
        false, "head radius (fraction of L)"));
    k.push_back(choice<HeadShape>(
        "render.head_shape", [](S& s) -> HeadShape& { return s.render.head_shape; },
        {{"sphere", HeadShape::kSphere},
         {"disc", HeadShape::kDisc},
         {"arrow", HeadShape::kArrow},
         {"none", HeadShape::kNone}},
        "agent head marker"));
    k.push_back(color_mode(
        "render.color",
        "colour by heading, one palette colour, or a quantity on render.colormap: speed |v|, "
        "height z, neighbours within R, local order (|mean heading| of those neighbours; grey "
        "without any), distance to the nearest neighbour; with render --from, \"column:NAME\" "
        "colours by the file's own per-agent column NAME (a LAMMPS dump's c_pe or type, an "
        "extended XYZ property, an H5MD particle element)"));
    k.push_back(choice<Colormap>(
        "render.colormap", [](S& s) -> Colormap& { return s.render.colormap; },
        {{"viridis", Colormap::kViridis},
         {"cividis", Colormap::kCividis},
         {"magma", Colormap::kMagma},
         {"coolwarm", Colormap::kCoolwarm}},
        "the map of a quantity's colours: perceptually uniform viridis, cividis (also for "
        "red-green colour blindness) and magma, or the diverging coolwarm; the sequential "
        "maps leave out the 15% that would vanish into the theme's background (the darkest "
        "on dark, the lightest on print)"));
    k.push_back(color_range(
        "render.color_range", [](S& s) -> ColorRange& { return s.render.color_range; },
        "the values the colormap spans: auto (0..L for z, 0..1 for order, 0..most for "
        "neighbours, else each frame's), frame (each frame's smallest to largest), first (the "
        "first frame's, then fixed), or [lo, hi]"));
    k.push_back(color(
        "render.palette_color",
        [](S& s) -> std::array<float, 3>& { return s.render.palette_color; },
        "agent colour in palette mode"));
    k.push_back(choice<Theme>(
        "render.theme", [](S& s) -> Theme& { return s.render.theme; },
        {{"dark", Theme::kDark}, {"print", Theme::kPrint}},
        "dark: light on near-black, for screens; print: dark ink on white, heading colours "
        "darkened for contrast, overlay without panels (render.background, render.cube_color and "
        "the overlay colours override it)"));
    k.push_back(themed_color(
        "render.background", [](S& s) -> ThemedRgb& { return s.render.background; },
        "background colour"));
    k.push_back(themed_color(
        "render.cube_color", [](S& s) -> ThemedRgb& { return s.render.cube_color; },
        "cube wireframe colour"));
    k.push_back(boolean(
        "render.cube_faces", [](S& s) -> bool& { return s.render.cube_faces; },
        "faint translucent cube faces"));
    k.push_back(int_key(
        "render.images", [](S& s) -> int& { return s.render.images; }, 0, 1,
        "1: also draw the periodic images of the cube's contents within 0.35 L of its faces, "
        "faded, so that structure across the faces shows (about 4 times the heads and trails "
        "to draw)"));
    k.push_back(highlight_key(
        "render.highlight", [](S& s) -> Highlight& { return s.render.highlight; },
        "agents picked out: drawn at full strength with render.highlight_trail, while the "
        "others fade to render.others_alpha (agents by index: a floc file's order, a LAMMPS "
        "dump's sorted by id)"));
    k.push_back(real(
        "render.highlight_trail", [](S& s) -> double& { return s.render.highlight_trail; }, 0, 1000,
        false, false, "trail of the highlighted agents (s); 0 = render.trail"));
    k.push_back(real(
        "render.others_alpha", [](S& s) -> double& { return s.render.others_alpha; }, 0, 1, false,
        false, "with render.highlight: how strongly the other agents are drawn"));
    k.push_back(boolean(
        "render.floor_grid", [](S& s) -> bool& { return s.render.floor_grid; },
        "faint grid on the z = 0 face"));
    // camera
    k.push_back(choice<CameraFrame>(
        "camera.frame", [](S& s) -> CameraFrame& { return s.render.camera.frame; },
        {{"lab", CameraFrame::kLab}, {"flock", CameraFrame::kFlock}},
        "lab: the cube as it is; flock: every position moved back by the flock's mean "
        "displacement since the first frame (and wrapped into the cube), trails too, so an "
        "ordered flock stands still and its inner structure shows"));
    k.push_back(choice<CameraFit>(
        "camera.fit", [](S& s) -> CameraFit& { return s.render.camera.fit; },
        {{"frame", CameraFit::kFrame}, {"clear", CameraFit::kClear}},
        "frame: the cube where the camera puts it; clear: the cube moved, and shrunk where "
        "needed, into the part of the frame the overlay's corner panels leave clear, so that "
        "no panel covers it"));
    k.push_back(choice<Projection>(
        "camera.projection", [](S& s) -> Projection& { return s.render.camera.projection; },
        {{"perspective", Projection::kPerspective}, {"orthographic", Projection::kOrthographic}},
        "projection"));
    k.push_back(real(
        "camera.azimuth", [](S& s) -> double& { return s.render.camera.azimuth; }, -360, 360, false,
        false, "degrees about z; 0 looks along +y"));
    k.push_back(real(
        "camera.elevation", [](S& s) -> double& { return s.render.camera.elevation; }, -90, 90,
        false, false, "degrees above the xy plane"));
    k.push_back(real(
        "camera.distance", [](S& s) -> double& { return s.render.camera.distance; }, 0.5, 100,
        false, false, "eye distance from the cube centre (units of L)"));
    k.push_back(real(
        "camera.fov", [](S& s) -> double& { return s.render.camera.fov; }, 1, 120, false, false,
        "vertical field of view (degrees)"));
    k.push_back(camera_keys(
        "camera.keys", [](S& s) -> std::vector<CameraKey>& { return s.render.camera.keys; },
        "camera keyframes: each value eases from key to key (monotone cubic: smooth, exact at "
        "the keys, no overshoot; azimuth the shorter way round), keys may give only some "
        "values, the others come from the camera.* keys; the orbit adds to the azimuth"));
    k.push_back(choice<KeyClock>(
        "camera.key_clock", [](S& s) -> KeyClock& { return s.render.camera.key_clock; },
        {{"movie", KeyClock::kMovie}, {"simulated", KeyClock::kSimulated}},
        "what camera.keys' times count: seconds of movie, or simulated seconds"));
    k.push_back(real(
        "camera.orbit_rate", [](S& s) -> double& { return s.render.camera.orbit_rate; }, -3600,
        3600, false, false, "azimuth change per second of movie (degrees/s)"));
    // overlay
    const std::vector<std::pair<std::string, Corner>> corners{
        {"top-left", Corner::kTopLeft},
        {"top-right", Corner::kTopRight},
        {"bottom-left", Corner::kBottomLeft},
        {"bottom-right", Corner::kBottomRight}};
    k.push_back(boolean(
        "overlay.plot", [](S& s) -> bool& { return s.render.overlay.plot; }, "draw the E(t) plot"));
    k.push_back(choice<Corner>(
        "overlay.plot_corner", [](S& s) -> Corner& { return s.render.overlay.plot_corner; },
        corners, "where the plot goes"));
    k.push_back(choice<TimeAxis>(
        "overlay.time_axis", [](S& s) -> TimeAxis& { return s.render.overlay.plot_time_axis; },
        {{"log", TimeAxis::kLog}, {"linear", TimeAxis::kLinear}}, "time axis of the plot"));
    k.push_back(real(
        "overlay.plot_width", [](S& s) -> double& { return s.render.overlay.plot_width; }, 0.05, 1,
        false, false, "plot width (fraction of the frame)"));
    k.push_back(real(
        "overlay.plot_height", [](S& s) -> double& { return s.render.overlay.plot_height; }, 0.05,
        1, false, false, "plot height (fraction of the frame)"));
    k.push_back(real(
        "overlay.plot_t_min", [](S& s) -> double& { return s.render.overlay.plot_t_min; }, 0, 1e12,
        false, false, "left end of the time axis (s); log axes need > 0"));
    k.push_back(real(
        "overlay.plot_t_max", [](S& s) -> double& { return s.render.overlay.plot_t_max; }, 0, 1e12,
        false, false, "right end of the time axis (s); 0 = run.duration"));
    k.push_back(boolean(
        "overlay.text", [](S& s) -> bool& { return s.render.overlay.text; },
        "draw the parameter text block"));
    k.push_back(choice<Corner>(
        "overlay.text_corner", [](S& s) -> Corner& { return s.render.overlay.text_corner; },
        corners, "where the text block goes"));
    k.push_back(boolean(
        "overlay.legend", [](S& s) -> bool& { return s.render.overlay.legend; },
        "draw the colour legend"));
    k.push_back(choice<Corner>(
        "overlay.legend_corner", [](S& s) -> Corner& { return s.render.overlay.legend_corner; },
        corners, "where the legend goes"));
    k.push_back(real(
        "overlay.font_size", [](S& s) -> double& { return s.render.overlay.font_size; }, 0, 512,
        false, false, "text size in pixels; 0 = height/45, at least 11 (or height/32)"));
    k.push_back(themed_color(
        "overlay.text_color", [](S& s) -> ThemedRgb& { return s.render.overlay.text_color; },
        "overlay text; labels, axes and ticks in a shade of it towards the background"));
    k.push_back(themed_color(
        "overlay.curve_color", [](S& s) -> ThemedRgb& { return s.render.overlay.curve_color; },
        "the E(t) curve and its current value"));
    k.push_back(panel_fill(
        "overlay.panel", [](S& s) -> PanelFill& { return s.render.overlay.panel; },
        "fill behind each overlay block (translucent); the dark theme's is a darker shade of "
        "the background, print's none"));
    k.push_back(overlay_labels(
        "overlay.labels",
        [](S& s) -> std::vector<OverlayLabel>& { return s.render.overlay.labels; }, corners,
        "texts shown between two simulated times, in a corner (bottom-left unless given; "
        "stacked with the panels there) or next to an agent's head (agent = its index, as "
        "render.highlight names agents, 0 to N - 1)"));
    // output
    k.push_back(text(
        "output.movie", [](S& s) -> std::string& { return s.output.movie; },
        "a file name ending in .mp4, or \"\" for none",
        [](const std::string& v) {
          return v.empty() || (is_file_name(v) && v.size() > 4 && v.substr(v.size() - 4) == ".mp4");
        },
        "movie file in the output directory"));
    k.push_back(boolean(
        "output.png", [](S& s) -> bool& { return s.output.png; },
        "also write frames/frame_NNNNNN.png"));
    k.push_back(boolean(
        "output.structure", [](S& s) -> bool& { return s.output.structure; },
        "also write structure.tsv (order tensor, principal radii, neighbour spacing, q4, q6 at "
        "the logged times) and gr.tsv (g(r) at the end)"));
    k.push_back(boolean(
        "output.still", [](S& s) -> bool& { return s.output.still; },
        "write still.png: first and last frame side by side (Fig. 2 style)"));
    k.push_back(boolean(
        "output.still_letters", [](S& s) -> bool& { return s.output.still_letters; },
        "still.png: the panel letters (a) and (b) above the two frames, in a strip of "
        "background, as a figure in a paper has them"));
    k.push_back(int_key(
        "output.still_gap", [](S& s) -> int& { return s.output.still_gap; }, 0, 1000,
        "still.png: pixels of background between the two frames"));
    k.push_back(int_key(
        "output.crf", [](S& s) -> int& { return s.output.crf; }, 0, 51,
        "x264 constant rate factor (lower = better)"));
    static const std::vector<std::string> presets{"ultrafast", "superfast", "veryfast",
                                                  "faster",    "fast",      "medium",
                                                  "slow",      "slower",    "veryslow"};
    k.push_back(text(
        "output.preset", [](S& s) -> std::string& { return s.output.preset; },
        "one of ultrafast, superfast, veryfast, faster, fast, medium, slow, slower, veryslow",
        [](const std::string& v) {
          return std::find(presets.begin(), presets.end(), v) != presets.end();
        },
        "x264 preset"));
    k.push_back(text(
        "output.codec", [](S& s) -> std::string& { return s.output.codec; },
        "one of \"auto\", \"libx264\", \"mpeg4\"",
        [](const std::string& v) { return v == "auto" || v == "libx264" || v == "mpeg4"; },
        "encoder: auto = libx264, else FFmpeg's built-in mpeg4"));
    k.push_back(int_key(
        "output.png_compression", [](S& s) -> int& { return s.output.png_compression; }, 0, 9,
        "zlib level of the PNG frames: 1 is the fastest that compresses (at 1080p about 1.6x "
        "the speed of 6 for files 1.2x larger), 0 stores them uncompressed; the pixels are the "
        "same"));
    k.push_back(text(
        "output.trajectory", [](S& s) -> std::string& { return s.output.trajectory; },
        "a file name ending in .h5 (H5MD) or .xyz (extended XYZ), or \"\" for none",
        [](const std::string& v) {
          auto ends = [&](const char* e) {
            const std::size_t n = std::strlen(e);
            return v.size() > n && v.compare(v.size() - n, n, e) == 0;
          };
          return v.empty() || (is_file_name(v) && (ends(".h5") || ends(".xyz")));
        },
        "trajectory file in the output directory: positions and velocities"));
    {
      Key t;
      t.name = "output.trajectory_every";
      t.allowed = "a period in s > 0, or \"render\"";
      t.doc =
          "trajectory period (simulated s), or \"render\": the states this scene's frames, "
          "trails and plot need, so the file re-renders the movie";
      t.read = [](const toml::node& n, Scene& s) -> std::string {
        if (n.is_string()) {
          if (n.value<std::string>().value() != "render") return "is not allowed";
          s.output.trajectory_every = 0;
          return "";
        }
        if (!n.is_number()) return "must be a number or \"render\"";
        const double v = number(n);
        if (!(std::isfinite(v) && v > 0 && v <= 1e12)) return "is out of range";
        s.output.trajectory_every = v;
        return "";
      };
      t.write = [](const Scene& s, toml::table& tt, const std::string& key) {
        if (s.output.trajectory_every > 0)
          put(tt, key, s.output.trajectory_every);
        else
          put(tt, key, std::string("render"));
      };
      k.push_back(std::move(t));
    }
    k.push_back(boolean(
        "output.trajectory_compression",
        [](S& s) -> bool& { return s.output.trajectory_compression; },
        "H5MD: shuffle + deflate (level 1) on positions and velocities: files ~18% smaller for "
        "~2% more run time with a state every 100 steps (N = 200; scripts/bench-trajectory)"));
    // camera.preset is handled apart (it sets azimuth and elevation).
    return k;
  }();
  return table;
}

const Key* find_key(const std::string& name) {
  for (const Key& k : keys())
    if (k.name == name) return &k;
  return nullptr;
}

std::string unknown_key_message(const std::string& name) {
  std::string best;
  std::size_t best_d = 4;
  for (const Key& k : keys()) {
    const std::size_t d = edit_distance(name, k.name);
    if (d < best_d) best_d = d, best = k.name;
  }
  if (name == "camera.preset") return "";
  std::string msg = "unknown key '" + name + "'";
  if (!best.empty()) return msg + " (did you mean '" + best + "'?; `floc keys` lists them all)";
  return msg + " (`floc keys` lists the allowed keys)";
}

std::string value_text(const toml::node& n);
std::string value_text(const toml::node& n) {
  std::ostringstream s;
  if (n.is_string())
    s << '"' << n.value<std::string>().value() << '"';
  else if (n.is_floating_point())
    s << shortest_float_text(n.value<double>().value());
  else if (const toml::table* t = n.as_table()) {
    s << "{";
    bool first = true;
    for (const auto& [k, v] : *t) {
      s << (first ? "" : ", ") << k.str() << " = " << value_text(v);
      first = false;
    }
    s << "}";
  } else if (const toml::array* a = n.as_array()) {
    // Long arrays (start.positions of many agents) shortened to stay one readable line.
    const std::size_t shown = a->size() > 6 ? 3 : a->size();
    s << "[";
    for (std::size_t i = 0; i < shown; ++i) s << (i ? ", " : "") << value_text((*a)[i]);
    if (shown < a->size()) s << ", ... (" << a->size() << " entries)";
    s << "]";
  } else
    n.visit([&](auto&& v) { s << v; });
  return s.str();
}

struct Origin {
  std::string where;  // "scenes/a.toml:12" or "--set model.noise=-1"
};

// Collects every leaf of the table as (dotted key, node).
void flatten(const toml::table& t, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, v] : t) {
    const std::string name =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table(); sub && prefix.empty())
      flatten(*sub, name, out);
    else
      out.emplace_back(name, &v);
  }
}

const std::map<std::string, std::pair<double, double>>& camera_presets() {
  static const std::map<std::string, std::pair<double, double>> p{
      {"iso", {35, 25}}, {"front", {0, 0}}, {"top", {0, 90}}, {"side", {90, 0}}};
  return p;
}

void toml_value(std::ostream& out, const toml::node& n);
std::vector<SceneEvent> read_events(const toml::table& table, const std::string& origin);

// The agents render.highlight and overlay.labels name against `agents` (`what` says where
// that count is from): the key at fault and the one-line error, or nothing.
std::optional<std::pair<std::string, std::string>> agent_index_problem(const RenderSettings& r,
                                                                       int agents,
                                                                       const std::string& what) {
  const std::string allowed =
      " (allowed: 0 to " + what + " - 1 = " + std::to_string(agents - 1) + ")";
  if (!r.highlight.ids.empty() && r.highlight.ids.back() >= agents)
    return std::pair{
        std::string("render.highlight"),
        "render.highlight names agent " + std::to_string(r.highlight.ids.back()) + allowed};
  for (const OverlayLabel& label : r.overlay.labels)
    if (label.agent >= agents)
      return std::pair{std::string("overlay.labels"), "overlay.labels: the label \"" + label.text +
                                                          "\" is pinned to agent " +
                                                          std::to_string(label.agent) + allowed};
  if (r.highlight.random > agents)
    return std::pair{std::string("render.highlight"),
                     "render.highlight = \"random:" + std::to_string(r.highlight.random) +
                         "\" is more than " + what + " = " + std::to_string(agents)};
  return std::nullopt;
}

Scene build(toml::table table, const std::string& origin, const std::vector<std::string>& overrides,
            const std::string& set_label = "--set", bool agents_from_file = false) {
  std::map<std::string, std::string> set_origin;
  // [[events]] are read once the rest of the scene is known (validated against it below).
  std::vector<SceneEvent> events;
  if (table.contains("events")) {
    events = read_events(table, origin);
    table.erase("events");
  }
  for (const std::string& o : overrides) {
    const std::size_t eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw SceneError(set_label + " " + o + ": expected key=value, e.g. " +
                       (set_label == "--set" ? "--set " : "") + "model.noise=50");
    const std::string key = o.substr(0, eq), value = o.substr(eq + 1);
    if (!find_key(key) && key != "camera.preset")
      throw SceneError(set_label + " " + o + ": " + unknown_key_message(key));
    toml::table parsed;
    bool as_toml = false;
    try {
      parsed = toml::parse("v = " + value);
      as_toml = true;
    } catch (const toml::parse_error&) {
    }
    try {
      if (as_toml && parsed.contains("v") && parsed.size() == 1)
        put(table, key, *parsed.get("v"));
      else
        put(table, key, value);
    } catch (const SceneError& e) {
      throw SceneError(set_label + " " + o + ": " + e.what());
    }
    set_origin[key] = set_label + " " + o;
  }

  Scene s;
  s.file = origin;
  s.agents_from_file = agents_from_file;
  s.name = std::filesystem::path(origin).stem().string();
  std::vector<std::pair<std::string, const toml::node*>> leaves;
  flatten(table, "", leaves);
  auto where = [&](const std::string& key, const toml::node& n) {
    if (auto it = set_origin.find(key); it != set_origin.end()) return it->second;
    const auto& src = n.source();
    return origin + ":" + std::to_string(src.begin.line);
  };
  // The camera preset goes first, so explicit azimuth/elevation override it.
  for (const auto& [key, node] : leaves) {
    if (key != "camera.preset") continue;
    const auto v = node->value<std::string>();
    const auto it = v ? camera_presets().find(*v) : camera_presets().end();
    if (it == camera_presets().end())
      throw SceneError(where(key, *node) + ": camera.preset = " + value_text(*node) +
                       " is not allowed (allowed: one of \"iso\", \"front\", \"top\", \"side\")");
    s.render.camera.azimuth = it->second.first;
    s.render.camera.elevation = it->second.second;
  }
  for (const auto& [key, node] : leaves) {
    if (key == "camera.preset") continue;
    const Key* k = find_key(key);
    if (!k) throw SceneError(where(key, *node) + ": " + unknown_key_message(key));
    s.given.push_back(key);
    const std::string problem = k->read(*node, s);
    if (!problem.empty())
      throw SceneError(where(key, *node) + ": " + key + " = " + value_text(*node) + " " + problem +
                       " (allowed: " + k->allowed + ")");
  }

  // Rules that join several keys.
  auto fail = [&](const std::string& key, const std::string& what) {
    std::string at = origin;
    for (const auto& [name, node] : leaves)
      if (name == key) at = where(key, *node);
    throw SceneError(at + ": " + what);
  };
  try {
    validate(s.sim);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    fail(what.substr(0, what.find(' ')), what);
  }
  if (s.output.structure && s.sim.model.agents < 2)
    fail("output.structure",
         "output.structure = true needs model.agents >= 2 (the structure is "
         "of pairs and neighbours)");
  if (!agents_from_file)
    if (const auto problem = agent_index_problem(s.render, s.sim.model.agents, "model.agents"))
      fail(problem->first, problem->second);
  if (s.render.width % 2 || s.render.height % 2)
    fail(s.render.width % 2 ? "render.width" : "render.height",
         "render.width x render.height = " + std::to_string(s.render.width) + "x" +
             std::to_string(s.render.height) + " must both be even (H.264 yuv420p)");
  const double end = s.frames.end > 0 ? s.frames.end : s.run.duration;
  if (s.frames.end > s.run.duration)
    fail("render.end", "render.end = " + format_number(s.frames.end) +
                           " is after run.duration = " + format_number(s.run.duration));
  if (s.frames.start > end)
    fail("render.start", "render.start = " + format_number(s.frames.start) +
                             " is after the last frame time " + format_number(end));
  if (s.frames.spacing == FrameSpacing::kLog && !(s.frames.start > 0))
    fail("render.start", "render.start = " + format_number(s.frames.start) +
                             " must be > 0 for render.schedule = \"log\"");
  if (s.render.overlay.plot_time_axis == TimeAxis::kLog && !(s.render.overlay.plot_t_min > 0))
    fail("overlay.plot_t_min", "overlay.plot_t_min must be > 0 for overlay.time_axis = \"log\"");
  // The step counter is exact up to 2^53 steps.
  const double equilibration =
      s.sim.start.state == StartState::kOrdered ? s.sim.start.equilibration : 0.0;
  const double steps = (s.run.duration + equilibration) / s.sim.integrator.dt;
  if (steps > 9007199254740992.0)
    fail("run.duration", "run.duration = " + format_number(s.run.duration) +
                             (equilibration > 0 ? " (plus start.equilibration)" : "") + " is " +
                             format_number(steps) + " steps of integrator.dt = " +
                             format_number(s.sim.integrator.dt) + " (allowed: at most 2^53)");
  if (!events.empty()) {
    s.events = std::move(events);
    Scene now = s;  // each event on top of the scene and the events before it
    for (std::size_t i = 0; i < s.events.size(); ++i) {
      const SceneEvent& e = s.events[i];
      if (e.time > s.run.duration)
        throw SceneError(origin + ": events: t = " + format_number(e.time) +
                         " is after run.duration = " + format_number(s.run.duration));
      now = apply_changes(now, e.set, origin + " (event at t = " + format_number(e.time) + ")");
    }
  }
  return s;
}

std::vector<SceneEvent> read_events(const toml::table& table, const std::string& origin) {
  const toml::node& node = *table.get("events");
  const toml::array* list = node.as_array();
  auto at = [&](const toml::node& n) {
    return origin + ":" + std::to_string(n.source().begin.line) + ": ";
  };
  const std::string form =
      "(allowed: [[events]] with t = SECONDS and set = { \"model.noise\" = 30 })";
  if (!list) throw SceneError(at(node) + "events must be an array of tables " + form);
  std::vector<SceneEvent> events;
  for (const toml::node& item : *list) {
    const toml::table* t = item.as_table();
    if (!t) throw SceneError(at(item) + "each of events must be a table " + form);
    SceneEvent e;
    for (const auto& [k, v] : *t)
      if (k.str() != "t" && k.str() != "set")
        throw SceneError(at(v) + "events: unknown key '" + std::string(k.str()) + "' " + form);
    const toml::node* time = t->get("t");
    const toml::table* set = t->get("set") ? t->get("set")->as_table() : nullptr;
    if (!time || !time->is_number() || !std::isfinite(number(*time)) || number(*time) < 0)
      throw SceneError(at(time ? *time : item) + "events: t must be a number >= 0 " + form);
    if (!set || set->empty())
      throw SceneError(at(item) + "events: set must be a table of keys and values " + form);
    e.time = number(*time);
    std::vector<std::pair<std::string, const toml::node*>> leaves;
    flatten(*set, "", leaves);
    for (const auto& [key, value] : leaves) {
      if (!find_key(key) && key != "camera.preset")
        throw SceneError(at(*value) + "events: " + unknown_key_message(key));
      if (!is_live_key(key))
        throw SceneError(at(*value) + "events: " + key +
                         " cannot change during a run (allowed: the live keys of `floc keys`)");
      std::ostringstream text;
      toml_value(text, *value);
      e.set.emplace_back(key, text.str());
    }
    events.push_back(std::move(e));
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const SceneEvent& a, const SceneEvent& b) { return a.time < b.time; });
  return events;
}

// TOML text, or the file `path` when `text` is null, as a table; SceneError on bad TOML.
toml::table parse_toml(const std::string* text, const std::string& origin) {
  try {
    return text ? toml::parse(*text, origin) : toml::parse_file(origin);
  } catch (const toml::parse_error& e) {
    throw SceneError(origin + ":" + std::to_string(e.source().begin.line) + ": " +
                     std::string(e.description()));
  }
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& origin,
                  const std::vector<std::string>& overrides, bool agents_from_file) {
  return build(parse_toml(&text, origin), origin, overrides, "--set", agents_from_file);
}

Scene load_scene_onto(const std::string& base_toml, const std::string& base_origin,
                      const std::string& path, const std::vector<std::string>& overrides) {
  toml::table table = parse_toml(&base_toml, base_origin);
  std::string origin = base_origin;
  if (!path.empty()) {
    const toml::table user = parse_toml(nullptr, path);
    // The file's keys replace the base's, one by one.
    std::vector<std::pair<std::string, const toml::node*>> leaves;
    flatten(user, "", leaves);
    for (const auto& [key, node] : leaves) {
      if (key == "camera.preset") {  // explicit angles of the base must not win over it
        if (auto* cam = table["camera"].as_table()) {
          cam->erase("azimuth");
          cam->erase("elevation");
        }
      }
      const std::string& name = key;  // C++20 lambdas cannot capture structured bindings
      node->visit([&](auto&& v) { put(table, name, v); });
    }
    origin = path;
  }
  for (const std::string& o : overrides)
    if (o.rfind("camera.preset=", 0) == 0)
      if (auto* cam = table["camera"].as_table()) {
        cam->erase("azimuth");
        cam->erase("elevation");
      }
  Scene s = build(std::move(table), origin, overrides);
  s.name = std::filesystem::path(path.empty() ? base_origin : path).stem().string();
  return s;
}

void check_color_columns(const Scene& scene, const std::vector<std::string>* file,
                         const std::string& from) {
  std::vector<const RenderSettings*> renders{&scene.render};
  std::vector<Scene> later;
  for (const SceneEvent& e : scene.events) later.push_back(scene_at(scene, e.time));
  for (const Scene& s : later) renders.push_back(&s.render);
  for (const RenderSettings* r : renders) {
    if (r->color_mode != ColorMode::kColumn) continue;
    const std::string key = "render.color = \"column:" + r->color_column + "\"";
    if (!file)
      throw SceneError(key +
                       " colours by a trajectory's own column: it needs floc render --from FILE "
                       "(allowed here: heading, palette, speed, z, neighbours, order, nearest)");
    if (std::find((*file).begin(), (*file).end(), r->color_column) != (*file).end()) continue;
    std::string have;
    for (const std::string& c : (*file)) have += (have.empty() ? "" : ", ") + c;
    throw SceneError(key + ": " + from + " has no per-agent column " + r->color_column +
                     (have.empty() ? std::string(" (it has none besides ids, positions and "
                                                 "velocities)")
                                   : " (allowed: " + have + ")"));
  }
}

void check_fits_in_memory(const Scene& scene, bool renders) {
  const MemoryEstimate sim = estimate_memory(scene.sim);
  double frames = 0;
  if (renders) {
    // Frames in flight (queues of the render, encode and PNG threads, llvmpipe's buffers)
    // and the trails (positions per sample, the geometry built from them).
    const double pixels = static_cast<double>(scene.render.width) * scene.render.height;
    frames = pixels * 4 * 16 +
             static_cast<double>(scene.sim.model.agents) * scene.frames.trail_samples * 4 * 3 * 4;
  }
  const double have =
      static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
  const double need = sim.total() + frames;
  if (!(have > 0) || need <= have) return;
  auto gib = [](double b) {
    return format_number(std::round(b / 1073741824.0 * 10) / 10) + " GiB";
  };
  // The keys behind the largest part.
  const std::string agents = "model.agents = " + std::to_string(scene.sim.model.agents);
  std::string why = agents;
  if (frames >= std::max({sim.agents, sim.history, sim.neighbors}))
    why = "frames of render.width x render.height = " + std::to_string(scene.render.width) + "x" +
          std::to_string(scene.render.height) +
          " and trails of render.trail_samples = " + std::to_string(scene.frames.trail_samples) +
          " for " + agents;
  else if (sim.neighbors >= std::max(sim.agents, sim.history))
    why = agents + " with " + format_number(std::round(sim.partners)) +
          " neighbours each within model.cutoff = " + format_number(scene.sim.model.cutoff) +
          " in model.box = " + format_number(scene.sim.model.box);
  else if (sim.history >= sim.agents)
    why =
        agents + " and the force history of model.delay = " + format_number(scene.sim.model.delay);
  throw SceneError(scene.file + ": the job needs about " + gib(need) + " (" + why +
                   "), more than this machine's " + gib(have) + " of memory");
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides,
                 bool agents_from_file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw SceneError(path +
                     ": no such scene file (allowed: a TOML file, or the name of a shipped scene: "
                     "floc scenes lists them)");
  return build(parse_toml(nullptr, path), path, overrides, "--set", agents_from_file);
}

void check_agent_indices(const Scene& scene, int agents, const std::string& from) {
  auto check = [&](const RenderSettings& r, const std::string& when) {
    if (const auto problem = agent_index_problem(r, agents, from + "'s agents"))
      throw SceneError(scene.file + when + ": " + problem->second);
  };
  check(scene.render, "");
  for (const SceneEvent& e : scene.events)
    check(scene_at(scene, e.time).render, " (event at t = " + format_number(e.time) + ")");
}

namespace {

toml::table resolved_table(const Scene& scene) {
  toml::table t;
  for (const Key& k : keys()) k.write(scene, t, k.name);
  if (!scene.events.empty()) {
    toml::array events;
    for (const SceneEvent& e : scene.events) {
      toml::table set;
      for (const auto& [key, value] : e.set) {
        toml::table parsed = toml::parse("v = " + value);
        set.insert_or_assign(key, *parsed.get("v"));
      }
      events.push_back(toml::table{{"t", e.time}, {"set", std::move(set)}});
    }
    t.insert("events", std::move(events));
  }
  return t;
}

}  // namespace

namespace {

// Scene values as JSON (nlohmann's, which prints every double in its shortest exact form).
nlohmann::ordered_json to_json(const toml::node& n) {
  if (const toml::table* t = n.as_table()) {
    nlohmann::ordered_json o = nlohmann::ordered_json::object();
    for (const auto& [k, v] : *t) o[std::string(k.str())] = to_json(v);
    return o;
  }
  if (const toml::array* a = n.as_array()) {
    nlohmann::ordered_json o = nlohmann::ordered_json::array();
    for (const toml::node& v : *a) o.push_back(to_json(v));
    return o;
  }
  if (const auto* str = n.as_string()) return str->get();
  if (n.is_boolean()) return n.value<bool>().value();
  if (n.is_integer()) return n.value<std::int64_t>().value();
  return n.value<double>().value();
}

// A TOML value as floc writes it: doubles in their shortest exact form (toml++ prints 17
// digits), always with a point or an exponent so that they read back as floats.
void toml_value(std::ostream& out, const toml::node& n) {
  if (const toml::table* t = n.as_table()) {  // inline: { a = 1, b = 2 }
    out << "{ ";
    bool first = true;
    for (const auto& [k, v] : *t) {
      out << (first ? "" : ", ") << k.str() << " = ";
      toml_value(out, v);
      first = false;
    }
    out << " }";
    return;
  }
  if (const toml::array* a = n.as_array()) {
    out << "[ ";
    for (std::size_t i = 0; i < a->size(); ++i) {
      if (i) out << ", ";
      toml_value(out, (*a)[i]);
    }
    out << " ]";
  } else if (n.is_floating_point()) {
    out << shortest_float_text(n.value<double>().value());
  } else if (n.is_string()) {
    // A basic string: backslash, quote and control characters escaped.
    out << '"';
    for (char c : n.as_string()->get()) {
      if (c == '"' || c == '\\') {
        out << '\\' << c;
      } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
        out << buf;
      } else {
        out << c;
      }
    }
    out << '"';
  } else if (n.is_boolean()) {
    out << (n.value<bool>().value() ? "true" : "false");
  } else {
    out << n.value<std::int64_t>().value();
  }
}

}  // namespace

std::string shortest_float_text(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // "n": inf and nan
  return s;
}

std::string resolved_json(const Scene& scene) {
  return to_json(resolved_table(scene)).dump(2);
}

std::string resolved_toml(const Scene& scene) {
  std::ostringstream s;
  bool first = true;
  for (const auto& [section, node] : resolved_table(scene)) {
    const toml::table* t = node.as_table();
    if (!t) continue;
    s << (first ? "" : "\n") << "[" << section.str() << "]\n";
    first = false;
    for (const auto& [key, value] : *t) {
      s << key.str() << " = ";
      toml_value(s, value);
      s << "\n";
    }
  }
  for (const SceneEvent& e : scene.events) {
    s << "\n[[events]]\nt = " << shortest_float_text(e.time) << "\nset = { ";
    for (std::size_t i = 0; i < e.set.size(); ++i)
      s << (i ? ", " : "") << '"' << e.set[i].first << "\" = " << e.set[i].second;
    s << " }\n";
  }
  return s.str();
}

bool is_live_key(const std::string& key) {
  static const std::set<std::string> model{
      "model.noise",        "model.delay",      "model.speed",
      "model.cutoff",       "model.repulsion",  "render.trail",
      "render.color",       "render.theme",     "render.background",
      "render.cube_color",  "render.colormap",  "render.color_range",
      "render.images",      "render.highlight", "render.highlight_trail",
      "render.others_alpha"};
  return model.count(key) || key.rfind("camera.", 0) == 0 || key.rfind("overlay.", 0) == 0;
}

TrailWindow trail_window(const Scene& scene) {
  const FrameSettings& f = scene.frames;
  const RenderSettings& r = scene.render;
  TrailWindow w{f.trail, f.trail_samples};
  if (!r.highlight.empty() && r.highlight_trail > f.trail && f.trail > 0) {
    const double per_second = (f.trail_samples - 1) / f.trail;
    w.length = r.highlight_trail;
    w.samples = static_cast<int>(std::min(4096.0, std::ceil(per_second * w.length) + 1));
  }
  return w;
}

std::vector<int> highlighted_agents(const Highlight& highlight, int agents, std::uint64_t seed) {
  std::vector<int> out;
  for (int i : highlight.ids)
    if (i < agents) out.push_back(i);
  if (highlight.random > 0) {
    // A partial Fisher-Yates shuffle on a 64-bit Mersenne twister (its output is fixed by the
    // standard; the distributions are not, so none is used).
    std::vector<int> all(static_cast<std::size_t>(agents));
    for (int i = 0; i < agents; ++i) all[static_cast<std::size_t>(i)] = i;
    std::mt19937_64 rng(seed ^ 0x686967686c696768ull);
    const int k = std::min(highlight.random, agents);
    for (int i = 0; i < k; ++i) {
      const auto j = static_cast<std::size_t>(i) +
                     static_cast<std::size_t>(rng() % static_cast<std::uint64_t>(agents - i));
      std::swap(all[static_cast<std::size_t>(i)], all[j]);
    }
    out.assign(all.begin(), all.begin() + k);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<std::string> live_key_names() {
  std::vector<std::string> names;
  for (const Key& k : keys())
    if (is_live_key(k.name)) names.push_back(k.name);
  return names;
}

std::string key_allowed(const std::string& key) {
  const Key* k = find_key(key);
  return k ? k->allowed : std::string();
}

std::int64_t event_step(double t, double dt) {
  const double steps = t / dt;
  const double nearest = std::round(steps);
  if (std::abs(steps - nearest) <= 1e-9 * std::max(1.0, nearest))
    return static_cast<std::int64_t>(nearest);
  return static_cast<std::int64_t>(std::ceil(steps));
}

Scene apply_changes(const Scene& scene, const std::vector<std::pair<std::string, std::string>>& set,
                    const std::string& origin, bool live_only) {
  std::vector<std::string> overrides;
  toml::table table = resolved_table(scene);
  table.erase("events");
  for (const auto& [key, value] : set) {
    const std::string o = key + "=" + value;
    if (!find_key(key) && key != "camera.preset")
      throw SceneError(origin + " " + o + ": " + unknown_key_message(key));
    if (live_only && !is_live_key(key))
      throw SceneError(origin + " " + o + ": " + key +
                       " cannot change during a run (allowed: the live keys of `floc keys`)");
    if (key == "camera.preset")  // explicit angles of the scene must not win over it
      if (auto* cam = table["camera"].as_table()) {
        cam->erase("azimuth");
        cam->erase("elevation");
      }
    overrides.push_back(o);
  }
  Scene next = build(std::move(table), scene.file, overrides, origin, scene.agents_from_file);
  next.file = scene.file;
  next.name = scene.name;
  next.given = scene.given;
  for (const auto& [key, value] : set)
    if (std::find(next.given.begin(), next.given.end(), key) == next.given.end())
      next.given.push_back(key);
  next.events = scene.events;
  return next;
}

Scene scene_at(const Scene& scene, double t) {
  Scene now = scene;
  for (const SceneEvent& e : scene.events)
    if (e.time <= t) now = apply_changes(now, e.set, scene.file);
  return now;
}

std::vector<std::string> scene_key_names() {
  std::vector<std::string> names;
  for (const Key& k : keys()) names.push_back(k.name);
  return names;
}

std::vector<std::string> key_sections() {
  std::vector<std::string> out;
  for (const Key& k : keys()) {
    const std::string sec = k.name.substr(0, k.name.find('.'));
    if (out.empty() || out.back() != sec) out.push_back(sec);
  }
  return out;
}

std::string describe_keys(const std::string& prefix, bool live_only) {
  const Scene defaults;
  const toml::table t = resolved_table(defaults);
  std::ostringstream s;
  std::string section;
  // "render" is the section render.*, "render.tr" the keys that start so.
  auto matches = [&](const std::string& name) {
    return prefix.empty() || name.rfind(prefix, 0) == 0 ||
           (prefix.find('.') == std::string::npos && name.rfind(prefix + ".", 0) == 0);
  };
  for (const Key& k : keys()) {
    const bool live = is_live_key(k.name);
    if (!matches(k.name) || (live_only && !live)) continue;
    const std::string sec = k.name.substr(0, k.name.find('.'));
    if (sec != section) {
      s << (section.empty() ? "" : "\n") << "[" << sec << "]\n";
      section = sec;
    }
    const toml::node* v = t.at_path(k.name).node();
    s << "  " << k.name << " = " << (v ? value_text(*v) : "?") << (live ? "  (live)" : "")
      << "\n      " << k.doc << " (allowed: " << k.allowed << ")\n";
  }
  const bool preset_live = is_live_key("camera.preset");
  if ((!live_only || preset_live) && matches("camera.preset"))
    s << (section.empty() ? "" : "\n")
      << "  camera.preset = \"iso\" | \"front\" | \"top\" | \"side\""
      << (preset_live ? "  (live)" : "")
      << "\n"
         "      sets camera.azimuth and camera.elevation (explicit keys win)\n";
  const std::string body = s.str();
  if (body.empty()) return {};
  return "# (live): the key can change while a run goes on, in [[events]] and in floc serve\n" +
         body;
}

}  // namespace floc
