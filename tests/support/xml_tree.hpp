#ifndef PDM_TESTS_SUPPORT_XML_TREE_HPP
#define PDM_TESTS_SUPPORT_XML_TREE_HPP
// A parsed XML document for tests that read back pdm's VTK files: expat (a
// conforming XML parser; Debian libexpat1-dev, which Cairo's headers pull in)
// checks that the text is well-formed and builds a small element tree.
#include <expat.h>

#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace pdm_test {

struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;  ///< character data directly inside the element
  std::vector<XmlElement> children;

  /// The attribute's value; throws if it is missing.
  const std::string& attribute(const std::string& key) const {
    const auto it = attributes.find(key);
    if (it == attributes.end()) throw std::runtime_error("<" + name + "> has no attribute " + key);
    return it->second;
  }
  /// Every descendant (any depth) named `tag`, in document order.
  std::vector<const XmlElement*> descendants(const std::string& tag) const {
    std::vector<const XmlElement*> out;
    for (const auto& c : children) {
      if (c.name == tag) out.push_back(&c);
      const auto deeper = c.descendants(tag);
      out.insert(out.end(), deeper.begin(), deeper.end());
    }
    return out;
  }
  /// The only child named `tag`; throws unless there is exactly one.
  const XmlElement& child(const std::string& tag) const {
    const XmlElement* found = nullptr;
    for (const auto& c : children)
      if (c.name == tag) {
        if (found) throw std::runtime_error("<" + name + "> has several <" + tag + ">");
        found = &c;
      }
    if (!found) throw std::runtime_error("<" + name + "> has no <" + tag + ">");
    return *found;
  }
};

/// Parses `text`; throws std::runtime_error with expat's message and line for
/// a document that is not well-formed.
inline XmlElement parse_xml(const std::string& text) {
  struct State {
    XmlElement root;
    std::vector<XmlElement*> open;
  } state;
  std::unique_ptr<XML_ParserStruct, decltype(&XML_ParserFree)> parser(XML_ParserCreate(nullptr), XML_ParserFree);
  XML_SetUserData(parser.get(), &state);
  XML_SetElementHandler(
      parser.get(),
      [](void* data, const XML_Char* name, const XML_Char** attrs) {
        auto& s = *static_cast<State*>(data);
        XmlElement* e = nullptr;
        if (s.open.empty()) {
          e = &s.root;
        } else {
          s.open.back()->children.emplace_back();
          e = &s.open.back()->children.back();
        }
        e->name = name;
        for (int k = 0; attrs[k]; k += 2) e->attributes[attrs[k]] = attrs[k + 1];
        s.open.push_back(e);
      },
      [](void* data, const XML_Char*) { static_cast<State*>(data)->open.pop_back(); });
  XML_SetCharacterDataHandler(parser.get(), [](void* data, const XML_Char* s, int len) {
    auto& st = *static_cast<State*>(data);
    if (!st.open.empty()) st.open.back()->text.append(s, std::size_t(len));
  });
  if (XML_Parse(parser.get(), text.data(), int(text.size()), 1) == XML_STATUS_ERROR)
    throw std::runtime_error(std::string("XML error: ") + XML_ErrorString(XML_GetErrorCode(parser.get())) + " at line " +
                             std::to_string(XML_GetCurrentLineNumber(parser.get())));
  return std::move(state.root);
}

/// The whitespace-separated numbers of a DataArray's text.
inline std::vector<double> xml_numbers(const XmlElement& e) {
  std::istringstream in(e.text);
  std::vector<double> v;
  for (std::string tok; in >> tok;) {
    std::size_t used = 0;
    v.push_back(std::stod(tok, &used));
    if (used != tok.size()) throw std::runtime_error("<" + e.name + "> holds '" + tok + "', not a number");
  }
  return v;
}

}  // namespace pdm_test

#endif  // PDM_TESTS_SUPPORT_XML_TREE_HPP
