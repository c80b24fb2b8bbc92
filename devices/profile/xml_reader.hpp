#pragma once
// Strict reading of profile XML (cutters, printers): one element at a time, unknown
// attributes and elements refused, numbers by std::from_chars, every fault a
// UserError "FILE:LINE: <element>: what". Internal to devices/profile.
#include <tinyxml2.h>

#include <algorithm>
#include <charconv>
#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <string_view>

#include "core/common/error.hpp"

namespace coverit::devices::detail {

using tinyxml2::XMLAttribute;
using tinyxml2::XMLElement;

// One element being read: knows the file, checks attributes strictly.
class Reader {
public:
  Reader(const std::string& file, const XMLElement* e) : file_(file), e_(e) {}

  [[noreturn]] void fail(const std::string& msg, int line = -1) const {
    throw UserError(file_, static_cast<std::size_t>(line < 0 ? e_->GetLineNum() : line),
                    "<" + std::string(e_->Name()) + ">: " + msg);
  }

  /// Every attribute of the element must be one of `allowed`.
  void allow(std::initializer_list<const char*> allowed) const {
    for (const XMLAttribute* a = e_->FirstAttribute(); a; a = a->Next()) {
      const bool ok = std::any_of(allowed.begin(), allowed.end(),
                                  [&](const char* n) { return std::string_view(n) == a->Name(); });
      if (!ok) fail("unknown attribute '" + std::string(a->Name()) + "'", a->GetLineNum());
    }
  }
  /// Child elements must be among `allowed`, each at most once unless listed in `repeated`.
  void allow_children(std::initializer_list<const char*> allowed, std::initializer_list<const char*> repeated = {}) const {
    std::set<std::string> seen;
    for (const XMLElement* c = e_->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string n = c->Name();
      const bool ok = std::any_of(allowed.begin(), allowed.end(), [&](const char* a) { return n == a; });
      if (!ok) throw UserError(file_, static_cast<std::size_t>(c->GetLineNum()), "unknown element <" + n + "> in <" + e_->Name() + ">");
      const bool rep = std::any_of(repeated.begin(), repeated.end(), [&](const char* a) { return n == a; });
      if (!rep && !seen.insert(n).second)
        throw UserError(file_, static_cast<std::size_t>(c->GetLineNum()), "element <" + n + "> given twice");
    }
  }

  const XMLAttribute* attr(const char* name) const { return e_->FindAttribute(name); }
  int line_of(const char* name) const {
    const XMLAttribute* a = attr(name);
    return a ? a->GetLineNum() : e_->GetLineNum();
  }

  std::optional<std::string> opt_str(const char* name) const {
    const XMLAttribute* a = attr(name);
    if (!a) return std::nullopt;
    return std::string(a->Value());
  }
  std::string str(const char* name) const {
    auto s = opt_str(name);
    if (!s) fail(std::string("missing attribute '") + name + "'");
    if (s->empty()) fail(std::string("attribute '") + name + "' is empty", line_of(name));
    return *s;
  }

  std::optional<double> opt_num(const char* name, double lo, double hi) const {
    auto s = opt_str(name);
    if (!s) return std::nullopt;
    double v = 0;
    const char* b = s->data();
    const char* end = b + s->size();
    auto [p, ec] = std::from_chars(b, end, v);
    if (ec != std::errc() || p != end || s->empty())
      fail(std::string("attribute '") + name + "': '" + *s + "' is not a number", line_of(name));
    if (!(v >= lo && v <= hi)) {
      char buf[64];
      auto r1 = std::to_chars(buf, buf + 30, lo);
      *r1.ptr++ = ' ';
      auto r2 = std::to_chars(r1.ptr, buf + 63, hi);
      std::string range(buf, r2.ptr);
      const auto sp = range.find(' ');
      fail(std::string("attribute '") + name + "': " + *s + " is out of range [" + range.substr(0, sp) + ", " +
               range.substr(sp + 1) + "]",
           line_of(name));
    }
    return v;
  }
  double num(const char* name, double lo, double hi) const {
    if (!attr(name)) fail(std::string("missing attribute '") + name + "'");
    return *opt_num(name, lo, hi);
  }
  int integer(const char* name, long lo, long hi) const {
    const double v = num(name, static_cast<double>(lo), static_cast<double>(hi));
    if (v != static_cast<double>(static_cast<long>(v)))
      fail(std::string("attribute '") + name + "' must be a whole number", line_of(name));
    return static_cast<int>(v);
  }
  std::optional<int> opt_integer(const char* name, long lo, long hi) const {
    if (!attr(name)) return std::nullopt;
    return integer(name, lo, hi);
  }
  /// "0x0b4d" or decimal.
  std::optional<long> opt_hex(const char* name, long lo, long hi) const {
    auto s = opt_str(name);
    if (!s) return std::nullopt;
    std::string_view t = *s;
    int base = 10;
    if (t.size() > 2 && t[0] == '0' && (t[1] == 'x' || t[1] == 'X')) {
      t.remove_prefix(2);
      base = 16;
    }
    long v = 0;
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v, base);
    if (ec != std::errc() || p != t.data() + t.size() || t.empty())
      fail(std::string("attribute '") + name + "': '" + *s + "' is not a number", line_of(name));
    if (v < lo || v > hi) fail(std::string("attribute '") + name + "': " + *s + " is out of range", line_of(name));
    return v;
  }
  std::optional<bool> opt_bool(const char* name) const {
    auto s = opt_str(name);
    if (!s) return std::nullopt;
    if (*s == "true") return true;
    if (*s == "false") return false;
    fail(std::string("attribute '") + name + "': '" + *s + "' is not true or false", line_of(name));
  }
  template <class T>
  T choice(const char* name, std::initializer_list<std::pair<const char*, T>> options, std::optional<T> dflt = std::nullopt) const {
    auto s = opt_str(name);
    if (!s) {
      if (dflt) return *dflt;
      fail(std::string("missing attribute '") + name + "'");
    }
    std::string names;
    for (const auto& [n, v] : options) {
      if (*s == n) return v;
      names += names.empty() ? "" : ", ";
      names += n;
    }
    fail(std::string("attribute '") + name + "': '" + *s + "' is not one of " + names, line_of(name));
  }
  /// Text content only, no child elements.
  std::string text() const {
    if (e_->FirstChildElement()) fail("takes text only, no elements");
    const char* t = e_->GetText();
    return t ? t : "";
  }
  const XMLElement* element() const { return e_; }

private:
  const std::string& file_;
  const XMLElement* e_;
};

/// Serial rates a UART and the host both know.
inline bool is_standard_baud(int b) {
  for (int s : {1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400, 250000, 460800, 921600})
    if (b == s) return true;
  return false;
}

/// Parses xml and returns its root, which must be <root_name>; throws UserError otherwise.
inline const tinyxml2::XMLElement* parse_root(tinyxml2::XMLDocument& doc, std::string_view xml, const std::string& file,
                                              const char* root_name) {
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    std::string msg = doc.ErrorStr() ? doc.ErrorStr() : "XML error";
    throw UserError(file, static_cast<std::size_t>(std::max(doc.ErrorLineNum(), 1)), "not well-formed XML: " + msg);
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root) throw UserError(file, 1, "empty document");
  if (std::string_view(root->Name()) != root_name)
    throw UserError(file, static_cast<std::size_t>(root->GetLineNum()),
                    std::string("root element must be <") + root_name + ">, not <" + root->Name() + ">");
  return root;
}

}  // namespace coverit::devices::detail
