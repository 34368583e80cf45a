// A KRL program as the editor tools see it: the .SRC and its .DAT as bytes, parsed by the KRL
// front end, with the motions of the .SRC (in source order, with their inline forms), the
// data-list declarations of the .DAT and the edits a command collects.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "edit/errors.h"
#include "edit/text.h"
#include "krl/ast.h"
#include "krl/diagnostics.h"
#include "krl/lexer.h"
#include "krl/source.h"

namespace krcell::edit {

/// One file: its bytes as on disk and its parse (positions map back to the bytes).
struct LoadedFile {
  std::string path;
  std::string raw;      ///< the file's bytes
  std::size_t bom = 0;  ///< 3 when the file starts with a UTF-8 byte order mark
  std::unique_ptr<krl::SourceManager> sources;
  const krl::SourceFile* file = nullptr;
  std::unique_ptr<krl::ast::Module> module;
  krl::DiagnosticSink diags;
  std::vector<krl::Token> tokens;
  std::unique_ptr<LineIndex> lines;

  /// Byte offset in `raw` of a front-end position.
  std::size_t offset_of(const krl::SourceLoc& loc) const;
  /// Byte offset in `raw` of a token.
  std::size_t offset_of(const krl::Token& t) const { return bom + t.offset; }
  Where where(std::size_t offset) const;
  Where where_line(std::uint32_t line) const { return Where{path, line, 1}; }
  /// The tokens on lines first..last (the lexer's tokens are in line order).
  std::span<const krl::Token> tokens_on(std::uint32_t first, std::uint32_t last) const;
};

/// Reads and parses a file; throws EditError (FileUnreadable).
std::unique_ptr<LoadedFile> load_file(const std::string& path);
/// Parses text held in memory under `path`.
std::unique_ptr<LoadedFile> parse_text(const std::string& path, std::string raw);

/// The .DAT beside a .SRC (same stem, extension in any case), or empty.
std::string find_dat_for(const std::string& src_path);

enum class PointKind : std::uint8_t { Cartesian, Axis };

/// Where the value of a motion point is written.
struct PointSite {
  int file = 0;               ///< 0 = the .SRC (an aggregate in the motion), 1 = the .DAT
  std::string name;           ///< data-list variable (upper case); empty for an aggregate
  std::size_t agg_begin = 0;  ///< offset of the '{' in that file
  PointKind kind = PointKind::Cartesian;
  std::uint32_t line = 0;
  bool operator==(const PointSite& o) const { return file == o.file && agg_begin == o.agg_begin; }
};

struct Motion {
  int index = 0;  ///< 1-based, in source order
  const krl::ast::MotionStmt* stmt = nullptr;
  std::uint32_t line = 0, col = 0;  ///< of the statement
  std::uint32_t first_line = 0;     ///< the block: the inline form's fold, or the statement
  std::uint32_t last_line = 0;
  int fold = -1;           ///< index into the .SRC's fold tree (inline form), or -1
  bool in_spline = false;  ///< a segment of SPLINE ... ENDSPLINE
  int nesting = 0;         ///< control structures around the statement
  std::optional<PointSite> target, aux;
  std::string target_text, aux_text;   ///< as written (messages)
  std::vector<std::string> data_refs;  ///< FDAT/PDAT/LDAT names used in the block (upper case)
};

struct DatDecl {
  std::string name;  ///< upper case
  std::string type;  ///< upper case type name: E6POS, FDAT, ...
  krl::ast::BaseType base = krl::ast::BaseType::None;
  std::uint32_t line = 0, col = 0;
  std::size_t init_begin = 0;  ///< offset of the initial value ('{' for aggregates), 0 if none
  bool has_init = false;
  bool global = false;
  bool alone = false;  ///< the only declaration on its line (can be deleted as a line)
};

/// Which motions a command works on: a .SRC line range or motion indices (1-based, inclusive).
struct Selection {
  std::optional<std::pair<std::uint32_t, std::uint32_t>> lines;
  std::optional<std::pair<int, int>> motions;
};

class Program {
 public:
  /// Loads a .SRC and the .DAT beside it; `require_dat` throws DatMissing when there is none.
  static std::unique_ptr<Program> load(const std::string& src_path, bool require_dat = true);
  /// From texts in memory (tests).
  static std::unique_ptr<Program> from_texts(const std::string& src_path, std::string src,
                                             const std::string& dat_path, std::string dat);

  LoadedFile& src() { return *files_[0]; }
  LoadedFile& dat() { return *files_[1]; }
  const LoadedFile& src() const { return *files_[0]; }
  const LoadedFile& dat() const { return *files_[1]; }
  const LoadedFile& file(int i) const { return *files_[i]; }
  LoadedFile& file(int i) { return *files_[i]; }
  bool has_dat() const { return files_[1] != nullptr; }

  const std::vector<Motion>& motions() const { return motions_; }
  const DatDecl* dat_decl(const std::string& upper_name) const;
  const std::map<std::string, DatDecl>& dat_decls() const { return decls_; }

  /// The motions of the selection (indices into motions()); throws EmptySelection.
  std::vector<int> select(const Selection& sel) const;

  /// The aggregate of a point site (throws BadPoint when the text is not an aggregate).
  Aggregate aggregate_at(const PointSite& site) const;
  /// The aggregate of a data-list variable's initial value.
  std::optional<Aggregate> dat_aggregate(const std::string& upper_name) const;

  /// Collected edits per file (0 = .SRC, 1 = .DAT).
  std::vector<Edit>& edits(int file) { return edits_[file]; }
  void add_edits(int file, std::vector<Edit> e);

  /// The fold of a motion's inline form.
  const krl::Fold* fold_of(const Motion& m) const;

 private:
  Program() = default;
  void index();
  void index_dat();
  void index_src();
  std::optional<PointSite> resolve_point(const krl::ast::Expr* e, std::string* text);

  std::unique_ptr<LoadedFile> files_[2];
  std::vector<Motion> motions_;
  std::map<std::string, DatDecl> decls_;
  std::vector<Edit> edits_[2];
};

/// Text of an expression as written (from its first byte to the end of its line part): used in
/// messages only.
std::string expr_text(const LoadedFile& f, const krl::ast::Expr* e);

}  // namespace krcell::edit
