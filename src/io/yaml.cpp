#include "yaml.hpp"

#include <stdexcept>

namespace invjac::io {

namespace {

constexpr int kMaxDepth = 64;

struct Line {
  int number = 0;  // 1-based, in the file
  int indent = 0;
  std::string text;  // without the indentation, the comment and trailing blanks
};

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// The line without a trailing comment (a '#' at the start or after a blank,
// outside quotes).
std::string withoutComment(const std::string& s) {
  char quote = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#' && (i == 0 || isBlank(s[i - 1]))) {
      return s.substr(0, i);
    }
  }
  return s;
}

class YamlParser {
 public:
  YamlParser(const std::string& text, const std::string& context) : context_(context) {
    std::size_t b = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
    int number = 0;
    while (b <= text.size()) {
      std::size_t e = text.find('\n', b);
      if (e == std::string::npos) e = text.size();
      ++number;
      std::string raw = withoutComment(text.substr(b, e - b));
      while (!raw.empty() && isBlank(raw.back())) raw.pop_back();
      std::size_t indent = 0;
      while (indent < raw.size() && raw[indent] == ' ') ++indent;
      if (indent < raw.size() && raw[indent] == '\t') fail(number, "a tab in the indentation");
      const std::string body = raw.substr(indent);
      const bool marker = body == "---" || body == "..." || body.rfind("--- ", 0) == 0;
      if (!body.empty() && body[0] != '%' && !marker) lines_.push_back({number, static_cast<int>(indent), body});
      b = e + 1;
    }
  }

  YamlNode document() {
    if (lines_.empty()) return {};
    YamlNode root = block(lines_[0].indent, 0);
    if (i_ < lines_.size()) fail(lines_[i_].number, "unexpected indentation");
    return root;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw std::runtime_error(context_ + ": malformed YAML at line " + std::to_string(line) + ": " + what);
  }

  static bool isItem(const std::string& t) { return t == "-" || t.rfind("- ", 0) == 0; }

  YamlNode block(int indent, int depth) {
    if (depth > kMaxDepth) fail(lines_[i_].number, "nested too deep");
    return isItem(lines_[i_].text) ? sequence(indent, depth) : mapping(indent, depth);
  }

  YamlNode sequence(int indent, int depth) {
    YamlNode node;
    node.kind = YamlNode::Kind::Sequence;
    while (i_ < lines_.size() && lines_[i_].indent == indent && isItem(lines_[i_].text)) {
      Line& l = lines_[i_];
      std::size_t start = 1;
      while (start < l.text.size() && l.text[start] == ' ') ++start;
      if (start >= l.text.size()) {  // "-" alone: the item is the block below
        ++i_;
        node.items.push_back(nested(indent, depth));
        continue;
      }
      // "- rest": rest is an item that starts at its own column.
      l.indent += static_cast<int>(start);
      l.text = l.text.substr(start);
      if (isItem(l.text) || mapKey(l.text).second != std::string::npos) {
        node.items.push_back(block(l.indent, depth + 1));
      } else {
        ++i_;
        node.items.push_back(value(l.text, l.indent, depth, l.number));
      }
    }
    return node;
  }

  YamlNode mapping(int indent, int depth) {
    YamlNode node;
    node.kind = YamlNode::Kind::Map;
    while (i_ < lines_.size() && lines_[i_].indent == indent) {
      const Line l = lines_[i_];
      if (isItem(l.text)) fail(l.number, "a sequence item among mapping keys");
      const auto [key, colon] = mapKey(l.text);
      if (colon == std::string::npos) fail(l.number, "expected 'key: value'");
      ++i_;
      std::string rest = l.text.substr(colon + 1);
      while (!rest.empty() && rest.front() == ' ') rest.erase(0, 1);
      node.fields.emplace_back(key, value(rest, indent, depth, l.number));
    }
    if (i_ < lines_.size() && lines_[i_].indent > indent) fail(lines_[i_].number, "unexpected indentation");
    return node;
  }

  // The key of "key: value" (quoted or plain) and the position of its colon
  // (npos: the line is no mapping entry).
  std::pair<std::string, std::size_t> mapKey(const std::string& t) const {
    if (!t.empty() && (t[0] == '"' || t[0] == '\'')) {
      const std::size_t close = t.find(t[0], 1);
      if (close == std::string::npos || close + 1 >= t.size() || t[close + 1] != ':') return {"", std::string::npos};
      return {t.substr(1, close - 1), close + 1};
    }
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] == '[' || t[i] == '{' || t[i] == '"' || t[i] == '\'') break;
      if (t[i] == ':' && (i + 1 == t.size() || t[i + 1] == ' ')) return {t.substr(0, i), i};
    }
    return {"", std::string::npos};
  }

  // What follows "key:" (or "- "): a tag is dropped; nothing means the block
  // below; a flow collection may go on over the next lines.
  YamlNode value(std::string rest, int indent, int depth, int line) {
    if (!rest.empty() && rest[0] == '!') {
      const std::size_t space = rest.find(' ');
      rest = space == std::string::npos ? "" : rest.substr(space + 1);
      while (!rest.empty() && rest.front() == ' ') rest.erase(0, 1);
    }
    if (rest.empty()) return nested(indent, depth);
    if (rest[0] == '[' || rest[0] == '{') {
      std::string flow = rest;
      while (!balanced(flow)) {
        if (i_ >= lines_.size()) fail(line, "an unclosed " + std::string(1, rest[0]));
        flow += " " + lines_[i_++].text;
      }
      std::size_t pos = 0;
      YamlNode n = flowValue(flow, pos, depth, line);
      skipSpaces(flow, pos);
      if (pos != flow.size()) fail(line, "text after a flow collection");
      return n;
    }
    YamlNode n;
    n.kind = YamlNode::Kind::Scalar;
    n.scalar = unquote(rest, line);
    return n;
  }

  YamlNode nested(int indent, int depth) {
    if (i_ < lines_.size() && lines_[i_].indent > indent) return block(lines_[i_].indent, depth + 1);
    // A sequence may sit at its key's own indentation.
    if (i_ < lines_.size() && lines_[i_].indent == indent && isItem(lines_[i_].text))
      return sequence(indent, depth + 1);
    return {};
  }

  static bool balanced(const std::string& s) {
    int open = 0;
    char quote = 0;
    for (char c : s) {
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '[' || c == '{') {
        ++open;
      } else if (c == ']' || c == '}') {
        --open;
      }
    }
    return open <= 0 && !quote;
  }

  static void skipSpaces(const std::string& s, std::size_t& pos) {
    while (pos < s.size() && (s[pos] == ' ' || s[pos] == '\t')) ++pos;
  }

  std::string unquote(const std::string& s, int line) const {
    if (s.empty() || (s[0] != '"' && s[0] != '\'')) return s;
    if (s.size() < 2 || s.back() != s[0]) fail(line, "an unclosed quote");
    return s.substr(1, s.size() - 2);
  }

  // A scalar inside a flow collection: quoted, or up to , ] } (and : for keys).
  std::string flowScalar(const std::string& s, std::size_t& pos, bool key, int line) const {
    skipSpaces(s, pos);
    if (pos < s.size() && (s[pos] == '"' || s[pos] == '\'')) {
      const std::size_t close = s.find(s[pos], pos + 1);
      if (close == std::string::npos) fail(line, "an unclosed quote");
      std::string v = s.substr(pos + 1, close - pos - 1);
      pos = close + 1;
      return v;
    }
    const std::size_t b = pos;
    while (pos < s.size() && s[pos] != ',' && s[pos] != ']' && s[pos] != '}' && !(key && s[pos] == ':')) ++pos;
    std::size_t e = pos;
    while (e > b && s[e - 1] == ' ') --e;
    return s.substr(b, e - b);
  }

  YamlNode flowValue(const std::string& s, std::size_t& pos, int depth, int line) {
    if (depth > kMaxDepth) fail(line, "nested too deep");
    skipSpaces(s, pos);
    YamlNode n;
    if (pos < s.size() && (s[pos] == '[' || s[pos] == '{')) {
      const bool map = s[pos] == '{';
      const char close = map ? '}' : ']';
      n.kind = map ? YamlNode::Kind::Map : YamlNode::Kind::Sequence;
      ++pos;
      skipSpaces(s, pos);
      if (pos < s.size() && s[pos] == close) {
        ++pos;
        return n;
      }
      for (;;) {
        if (map) {
          const std::string key = flowScalar(s, pos, true, line);
          if (pos >= s.size() || s[pos] != ':') fail(line, "expected ':' in a flow mapping");
          ++pos;
          n.fields.emplace_back(key, flowValue(s, pos, depth + 1, line));
        } else {
          n.items.push_back(flowValue(s, pos, depth + 1, line));
        }
        skipSpaces(s, pos);
        if (pos < s.size() && s[pos] == ',') {
          ++pos;
          continue;
        }
        if (pos < s.size() && s[pos] == close) {
          ++pos;
          return n;
        }
        fail(line, std::string("expected ',' or '") + close + "'");
      }
    }
    n.kind = YamlNode::Kind::Scalar;
    n.scalar = flowScalar(s, pos, false, line);
    return n;
  }

  std::vector<Line> lines_;
  std::size_t i_ = 0;
  const std::string& context_;
};

}  // namespace

const YamlNode* YamlNode::find(const std::string& key) const {
  for (const auto& [k, v] : fields)
    if (k == key) return &v;
  return nullptr;
}

YamlNode parseYaml(const std::string& text, const std::string& context) { return YamlParser(text, context).document(); }

}  // namespace invjac::io
