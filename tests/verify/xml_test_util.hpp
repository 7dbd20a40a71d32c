#pragma once
// Reading test outputs back with libxml2: JUnit XML with its XML parser, HTML
// (as headless Chromium serialises the DOM) with its HTML parser, and XPath
// queries on either. An independent reader of what the report writers write.

#include <libxml/HTMLparser.h>
#include <libxml/parser.h>
#include <libxml/xpath.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace uavform::test {

struct XmlDocFree {
  void operator()(xmlDoc* d) const { xmlFreeDoc(d); }
};
using XmlDoc = std::unique_ptr<xmlDoc, XmlDocFree>;

/// Parses XML strictly: nullptr when it is not well-formed.
inline XmlDoc ParseXml(const std::string& text) {
  return XmlDoc(xmlReadMemory(text.data(), static_cast<int>(text.size()), "test.xml", "UTF-8", XML_PARSE_NONET));
}

inline XmlDoc ParseHtml(const std::string& text) {
  return XmlDoc(htmlReadMemory(text.data(), static_cast<int>(text.size()), "test.html", "UTF-8",
                               HTML_PARSE_NONET | HTML_PARSE_NOERROR | HTML_PARSE_NOWARNING));
}

/// The nodes matching an XPath expression, relative to node (the document when null).
inline std::vector<xmlNode*> Select(xmlDoc* doc, const std::string& xpath, xmlNode* node = nullptr) {
  std::unique_ptr<xmlXPathContext, decltype(&xmlXPathFreeContext)> ctx(xmlXPathNewContext(doc), xmlXPathFreeContext);
  if (node) ctx->node = node;
  std::unique_ptr<xmlXPathObject, decltype(&xmlXPathFreeObject)> r(
      xmlXPathEvalExpression(reinterpret_cast<const xmlChar*>(xpath.c_str()), ctx.get()), xmlXPathFreeObject);
  if (!r) throw std::runtime_error("bad XPath " + xpath);
  std::vector<xmlNode*> out;
  if (r->nodesetval) {
    for (int i = 0; i < r->nodesetval->nodeNr; ++i) out.push_back(r->nodesetval->nodeTab[i]);
  }
  return out;
}

/// An attribute's value ("" when absent).
inline std::string Attr(xmlNode* n, const char* name) {
  xmlChar* v = xmlGetProp(n, reinterpret_cast<const xmlChar*>(name));
  std::string s = v ? reinterpret_cast<const char*>(v) : "";
  xmlFree(v);
  return s;
}

/// All text inside a node.
inline std::string Text(xmlNode* n) {
  xmlChar* v = xmlNodeGetContent(n);
  std::string s = v ? reinterpret_cast<const char*>(v) : "";
  xmlFree(v);
  return s;
}

}  // namespace uavform::test
