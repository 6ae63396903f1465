#include "xml.hpp"

#include <cctype>
#include <stdexcept>

namespace invjac::io {

namespace {

bool isNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' || c == ':' ||
         static_cast<unsigned char>(c) >= 0x80;
}

void appendUtf8(std::string& out, unsigned long cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

class XmlParser {
 public:
  XmlParser(const std::string& text, const std::string& context) : s_(text), context_(context) {}

  XmlElement document() {
    if (s_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;  // UTF-8 byte order mark
    skipMisc();
    if (!at("<") || pos_ + 1 >= s_.size() || !isNameChar(s_[pos_ + 1])) fail("no root element");
    XmlElement root = element(0);
    skipMisc();
    if (pos_ < s_.size()) fail("content after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    int line = 1;
    for (std::size_t i = 0; i < pos_ && i < s_.size(); ++i) line += s_[i] == '\n';
    throw std::runtime_error(context_ + ": malformed XML at line " + std::to_string(line) + ": " + what);
  }
  bool at(const char* token) const { return s_.compare(pos_, std::char_traits<char>::length(token), token) == 0; }
  void skipSpace() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  void skipPast(const char* end, const char* what) {
    const std::size_t e = s_.find(end, pos_);
    if (e == std::string::npos) fail(std::string("unterminated ") + what);
    pos_ = e + std::char_traits<char>::length(end);
  }
  // Comments, processing instructions and the DOCTYPE, outside elements.
  void skipMisc() {
    for (;;) {
      skipSpace();
      if (at("<!--")) {
        skipPast("-->", "comment");
      } else if (at("<?")) {
        skipPast("?>", "processing instruction");
      } else if (at("<!DOCTYPE")) {
        if (s_.find('[', pos_) < s_.find('>', pos_)) fail("a DOCTYPE with an internal subset is not supported");
        skipPast(">", "DOCTYPE");
      } else {
        return;
      }
    }
  }
  std::string name() {
    const std::size_t b = pos_;
    while (pos_ < s_.size() && isNameChar(s_[pos_])) ++pos_;
    if (b == pos_) fail("expected a name");
    return s_.substr(b, pos_ - b);
  }
  // Character data up to `stop` (a quote, or '<' for text), entities decoded.
  std::string characters(char stop) {
    std::string out;
    while (pos_ < s_.size() && s_[pos_] != stop) {
      if (s_[pos_] == '<') fail("'<' inside an attribute value");
      if (s_[pos_] != '&') {
        out += s_[pos_++];
        continue;
      }
      const std::size_t semi = s_.find(';', pos_);
      if (semi == std::string::npos || semi - pos_ > 12) fail("bad entity reference");
      const std::string ent = s_.substr(pos_ + 1, semi - pos_ - 1);
      pos_ = semi + 1;
      if (ent == "lt") out += '<';
      else if (ent == "gt") out += '>';
      else if (ent == "amp") out += '&';
      else if (ent == "quot") out += '"';
      else if (ent == "apos") out += '\'';
      else if (ent.size() > 1 && ent[0] == '#') {
        try {
          const bool hex = ent[1] == 'x';
          std::size_t used = 0;
          const unsigned long cp = std::stoul(ent.substr(hex ? 2 : 1), &used, hex ? 16 : 10);
          if (used != ent.size() - (hex ? 2 : 1) || cp == 0 || cp > 0x10FFFF) throw std::invalid_argument(ent);
          appendUtf8(out, cp);
        } catch (const std::exception&) {
          fail("bad character reference &" + ent + ";");
        }
      } else {
        fail("unknown entity &" + ent + ";");
      }
    }
    return out;
  }

  XmlElement element(int depth) {
    if (depth > 100) fail("elements nested more than 100 deep");
    XmlElement e;
    ++pos_;  // '<'
    e.name = name();
    for (;;) {
      skipSpace();
      if (at("/>")) {
        pos_ += 2;
        return e;
      }
      if (at(">")) {
        ++pos_;
        break;
      }
      std::string key = name();
      skipSpace();
      if (!at("=")) fail("expected '=' after attribute " + key);
      ++pos_;
      skipSpace();
      if (pos_ >= s_.size() || (s_[pos_] != '"' && s_[pos_] != '\'')) fail("expected a quoted attribute value");
      const char quote = s_[pos_++];
      std::string value = characters(quote);
      if (pos_ >= s_.size()) fail("unterminated attribute value");
      ++pos_;
      e.attributes.emplace_back(std::move(key), std::move(value));
    }
    content(e, depth);
    return e;
  }

  void content(XmlElement& e, int depth) {
    for (;;) {
      if (pos_ >= s_.size()) fail("element <" + e.name + "> is not closed");
      if (at("</")) {
        pos_ += 2;
        const std::string closing = name();
        if (closing != e.name) fail("</" + closing + "> closes <" + e.name + ">");
        skipSpace();
        if (!at(">")) fail("expected '>'");
        ++pos_;
        return;
      }
      if (at("<!--")) {
        skipPast("-->", "comment");
      } else if (at("<![CDATA[")) {
        const std::size_t b = pos_ + 9;
        skipPast("]]>", "CDATA section");
        e.text += s_.substr(b, pos_ - 3 - b);
      } else if (at("<?")) {
        skipPast("?>", "processing instruction");
      } else if (at("<")) {
        e.children.push_back(element(depth + 1));
      } else {
        e.text += characters('<');
      }
    }
  }

  const std::string& s_;
  const std::string& context_;
  std::size_t pos_ = 0;
};

}  // namespace

const XmlElement* XmlElement::child(const std::string& child_name) const {
  for (const XmlElement& c : children)
    if (c.name == child_name) return &c;
  return nullptr;
}

std::string XmlElement::trimmedText() const {
  const std::size_t b = text.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const std::size_t e = text.find_last_not_of(" \t\r\n");
  return text.substr(b, e - b + 1);
}

XmlElement parseXml(const std::string& text, const std::string& context) { return XmlParser(text, context).document(); }

}  // namespace invjac::io
