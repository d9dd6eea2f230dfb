// Code snippets in docs/*.md and README.md cannot drift: a fenced block directly after a line
//   <!-- cut from examples/first_scene.cpp -->
// must appear, line for line (trailing blanks ignored; the whole block may be indented in the file
// by a constant number of spaces, e.g. when cut from a function body), as consecutive lines of that
// file, which is compiled (examples/, include/, tests/: the snippets that are not part of an
// example are in tests/unit/docs/snippets.cpp, compiled and run by this area; CMake blocks are cut
// from tests/package/CMakeLists.txt, which the package tests configure and build). Every fenced
// block must carry the marker unless it is a shell block (```sh) or plain text (```text: a folder
// tree, an output): an unmarked C++ or CMake block fails the test, so a new snippet cannot skip the
// check. getting-started.md must show the first scene, so the check cannot pass by finding nothing.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;
const fs::path root = AWJ_SOURCE_DIR;

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream f(p);
  std::vector<std::string> v;
  for (std::string l; std::getline(f, l);) {
    while (!l.empty() && (l.back() == ' ' || l.back() == '\r' || l.back() == '\t')) l.pop_back();
    v.push_back(l);
  }
  return v;
}

struct snippet {
  std::string doc, source, info;  // info: the fence's language tag
  std::size_t doc_line = 0;
  std::vector<std::string> body;
};

std::vector<snippet> marked_snippets(const fs::path& doc) {
  const auto d = lines_of(doc);
  const std::string tag = "<!-- cut from ";
  std::vector<snippet> out;
  for (std::size_t i = 0; i + 1 < d.size(); ++i) {
    if (d[i].rfind(tag, 0) != 0) continue;
    snippet s;
    s.info = d[i + 1].rfind("```", 0) == 0 ? d[i + 1].substr(3) : "";
    s.doc = doc.filename().string();
    s.doc_line = i + 1;
    s.source = d[i].substr(tag.size(), d[i].find(" -->") - tag.size());
    std::size_t j = i + 1;
    if (d[j].rfind("```", 0) != 0) {
      s.body = {"<no fenced block after the marker>"};
      out.push_back(s);
      continue;
    }
    for (++j; j < d.size() && d[j].rfind("```", 0) != 0; ++j) s.body.push_back(d[j]);
    out.push_back(s);
  }
  return out;
}

// body occurs as consecutive lines of file, every non-empty line indented there by the same
// number of spaces (blank lines match blank lines)
bool occurs_in(const std::vector<std::string>& body, const std::vector<std::string>& file) {
  if (body.empty() || body.size() > file.size()) return false;
  std::size_t first = 0;
  while (first < body.size() && body[first].empty()) ++first;
  if (first == body.size()) return false;
  for (std::size_t k = 0; k + body.size() <= file.size(); ++k) {
    const std::string& f0 = file[k + first];
    if (f0.size() < body[first].size() || f0.compare(f0.size() - body[first].size(), std::string::npos, body[first]) != 0) continue;
    const std::string indent = f0.substr(0, f0.size() - body[first].size());
    if (indent.find_first_not_of(' ') != std::string::npos) continue;
    bool ok = true;
    for (std::size_t m = 0; m < body.size() && ok; ++m) ok = body[m].empty() ? file[k + m].empty() : file[k + m] == indent + body[m];
    if (ok) return true;
  }
  return false;
}

// every fenced block of a markdown file: (line number of the opening fence, info string, marked)
struct block {
  std::size_t line;
  std::string info;
  bool marked;
};
std::vector<block> fenced_blocks(const fs::path& doc) {
  const auto d = lines_of(doc);
  std::vector<block> out;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d[i].rfind("```", 0) != 0) continue;
    out.push_back({i + 1, d[i].substr(3), i > 0 && d[i - 1].rfind("<!-- cut from ", 0) == 0});
    for (++i; i < d.size() && d[i].rfind("```", 0) != 0; ++i) {
    }
  }
  return out;
}

std::vector<fs::path> documents() {
  std::vector<fs::path> v{root / "README.md"};
  for (const auto& e : fs::directory_iterator(root / "docs"))
    if (e.path().extension() == ".md") v.push_back(e.path());
  return v;
}
}  // namespace

TEST_CASE("docs: every snippet marked as cut from a compiled file matches that file line for line") {
  int checked = 0;
  for (const auto& doc : documents()) {
    for (const auto& s : marked_snippets(doc)) {
      INFO(s.doc << ":" << s.doc_line << " cut from " << s.source);
      REQUIRE(fs::exists(root / s.source));
      CHECK(occurs_in(s.body, lines_of(root / s.source)));
      ++checked;
    }
  }
  MESSAGE(checked << " snippets checked");
  CHECK(checked > 0);
}

TEST_CASE("docs: getting-started shows the first scene cut from examples/first_scene.cpp") {
  const auto s = marked_snippets(root / "docs" / "getting-started.md");
  int first = 0;
  for (const auto& x : s) first += x.source == "examples/first_scene.cpp" && x.body.size() >= 20;
  CHECK(first >= 1);
}

TEST_CASE("docs: the snippet check notices a changed line") {
  // the check itself must be able to fail: one changed line is not found
  const auto file = lines_of(root / "examples" / "first_scene.cpp");
  REQUIRE(file.size() > 12);
  std::vector<std::string> body(file.begin() + 5, file.begin() + 12);
  CHECK(occurs_in(body, file));
  body[3] += " // edited";
  CHECK_FALSE(occurs_in(body, file));
}

TEST_CASE("docs: every code block of docs and README is cut from a compiled file unless it is shell or text") {
  int code = 0;
  for (const auto& doc : documents())
    for (const auto& b : fenced_blocks(doc)) {
      INFO(doc.filename().string() << ":" << b.line << " ```" << b.info);
      const bool exempt = b.info == "sh" || b.info == "text";
      CHECK((b.marked || exempt));
      code += b.marked;
    }
  CHECK(code >= 10);  // at least the C++ and CMake snippets the docs hold today
}

TEST_CASE("docs: the snippet check accepts a block indented as a whole and refuses a re-indented line") {
  const std::vector<std::string> file{"void f() {", "  int a = 1;", "", "  if (a) {", "    ++a;", "  }", "}"};
  CHECK(occurs_in({"int a = 1;", "", "if (a) {", "  ++a;", "}"}, file));
  CHECK_FALSE(occurs_in({"int a = 1;", "", "if (a) {", "++a;", "}"}, file));
  CHECK_FALSE(occurs_in({"int a = 1;", "x", "if (a) {"}, file));
}
