#include "scenarios/reports/series_h5.h"

#include <hdf5.h>
#include <zlib.h>

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <mutex>
#include <type_traits>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/version.h"

namespace exo::scenarios {

namespace fs = std::filesystem;
static_assert(std::is_same_v<hid_t, std::int64_t>, "H5SeriesFile stores an hid_t as std::int64_t");

namespace {

/// Every HDF5 call of the process goes through this lock (Debian's serial library is not built
/// thread-safe). Its first use also turns off the library's printing of error stacks: errors
/// become exo::Error.
std::unique_lock<std::mutex> lockHdf5() {
  static std::mutex mutex;
  static const bool quiet = [] { return H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) >= 0; }();
  (void)quiet;
  return std::unique_lock<std::mutex>(mutex);
}

/// An HDF5 identifier released when it goes out of scope (H5Idec_ref closes any kind).
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : m_id(id) {}
  ~Handle() { reset(); }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : m_id(o.m_id) { o.m_id = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      m_id = o.m_id;
      o.m_id = -1;
    }
    return *this;
  }
  hid_t get() const { return m_id; }
  bool valid() const { return m_id >= 0; }
  void reset() {
    if (m_id >= 0) H5Idec_ref(m_id);
    m_id = -1;
  }

 private:
  hid_t m_id{-1};
};

/// `id` when it is valid, else throws "FILE: WHAT".
hid_t check(hid_t id, const fs::path& file, const std::string& what) {
  EXO_THROW_UNLESS(id >= 0, "{}: {}", file.string(), what);
  return id;
}
void check(herr_t status, const fs::path& file, const std::string& what) {
  EXO_THROW_UNLESS(status >= 0, "{}: {}", file.string(), what);
}

Handle openFile(const fs::path& file) {
  EXO_THROW_UNLESS(fs::exists(file), "{}: no such file (expected an HDF5 series file)", file.string());
  EXO_THROW_UNLESS(H5Fis_hdf5(file.c_str()) > 0, "{}: not an HDF5 file", file.string());
  return Handle(check(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), file, "cannot open (HDF5)"));
}

std::string objectPath(const std::string& path) { return path.empty() ? "/" : path; }

bool linkExists(hid_t loc, const std::string& path) {
  // Each component in turn: H5Lexists fails on a path whose parent is missing.
  if (path.empty() || path == "/") return true;
  std::string prefix;
  std::size_t start = path[0] == '/' ? 1 : 0;
  if (start == 1) prefix = "/";
  while (start < path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    prefix += path.substr(start, end - start);
    if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    prefix += '/';
    start = end + 1;
  }
  return true;
}

/// A group creation property list that tracks (and indexes) creation order, so groups list
/// their children in the order they were written.
Handle orderedGroupList(hid_t cls) {
  Handle p(H5Pcreate(cls));
  if (p.valid()) H5Pset_link_creation_order(p.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
  return p;
}

Handle createGroupPath(hid_t file, const std::string& group, const fs::path& name) {
  if (linkExists(file, group)) return Handle(check(H5Gopen2(file, group.c_str(), H5P_DEFAULT), name, "cannot open group '" + group + "'"));
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  const Handle gcpl = orderedGroupList(H5P_GROUP_CREATE);
  return Handle(check(H5Gcreate2(file, group.c_str(), lcpl.get(), gcpl.get(), H5P_DEFAULT), name,
                      "cannot create group '" + group + "'"));
}

void writeTextAttribute(hid_t obj, const std::string& name, const std::string& text, const fs::path& file) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  Handle space(H5Screate(H5S_SCALAR));
  Handle attr(check(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), file,
                    "cannot create attribute '" + name + "'"));
  const char* data = text.c_str();
  check(H5Awrite(attr.get(), type.get(), &data), file, "cannot write attribute '" + name + "'");
}

void writeNumberAttribute(hid_t obj, const std::string& name, double value, const fs::path& file) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  Handle space(H5Screate(H5S_SCALAR));
  Handle attr(check(H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), file,
                    "cannot create attribute '" + name + "'"));
  check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value), file, "cannot write attribute '" + name + "'");
}

/// The text attribute `name` of `obj`, variable or fixed length; nullopt when absent.
std::optional<std::string> readTextAttribute(hid_t obj, const std::string& name, const fs::path& file,
                                             const std::string& where) {
  if (H5Aexists(obj, name.c_str()) <= 0) return std::nullopt;
  Handle attr(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), file, "cannot open attribute '" + name + "'"));
  Handle type(H5Aget_type(attr.get()));
  EXO_THROW_UNLESS(H5Tget_class(type.get()) == H5T_STRING, "{}: {} attribute '{}': expected a string", file.string(),
                   where, name);
  Handle space(H5Aget_space(attr.get()));
  EXO_THROW_UNLESS(H5Sget_simple_extent_npoints(space.get()) == 1, "{}: {} attribute '{}': expected one string",
                   file.string(), where, name);
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1));
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    char* data = nullptr;
    check(H5Aread(attr.get(), mem.get(), &data), file, "cannot read attribute '" + name + "'");
    std::string out = data ? data : "";
    H5free_memory(data);
    return out;
  }
  const std::size_t size = H5Tget_size(type.get());
  std::string out(size, '\0');
  Handle mem(H5Tcopy(type.get()));
  check(H5Aread(attr.get(), mem.get(), out.data()), file, "cannot read attribute '" + name + "'");
  out.resize(std::min(out.find('\0'), out.size()));
  return out;
}

std::vector<std::string> childNames(hid_t group, const fs::path& file, const std::string& where) {
  H5G_info_t info;
  check(H5Gget_info(group, &info), file, "cannot read group '" + where + "'");
  // Creation order when the group tracks it (ours do), else names in alphabetical order.
  Handle gcpl(H5Gget_create_plist(group));
  unsigned flags = 0;
  if (gcpl.valid()) H5Pget_link_creation_order(gcpl.get(), &flags);
  const H5_index_t index = (flags & H5P_CRT_ORDER_INDEXED) ? H5_INDEX_CRT_ORDER : H5_INDEX_NAME;
  std::vector<std::string> out;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t n = H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    check(static_cast<herr_t>(n < 0 ? -1 : 0), file, "cannot list group '" + where + "'");
    std::string name(static_cast<std::size_t>(n) + 1, '\0');
    H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(n));
    out.push_back(name);
  }
  return out;
}

/// A run group's columns: each 1-D float64 dataset with its unit, all of the same length.
struct OpenRun {
  Handle file, group;
  std::vector<std::string> names, units;
  std::vector<Handle> datasets;
  std::size_t rows{0};
};

OpenRun openRun(const fs::path& file, const std::string& group) {
  OpenRun r;
  r.file = openFile(file);
  EXO_THROW_UNLESS(linkExists(r.file.get(), group), "{}: no group '{}' (expected a run's series)", file.string(), group);
  r.group = Handle(check(H5Gopen2(r.file.get(), group.c_str(), H5P_DEFAULT), file, "cannot open group '" + group + "'"));
  for (const std::string& name : childNames(r.group.get(), file, group)) {
    H5O_info_t info;
    check(H5Oget_info_by_name(r.group.get(), name.c_str(), &info, H5P_DEFAULT), file,
          fmt::format("cannot inspect '{}/{}'", group, name));
    if (info.type != H5O_TYPE_DATASET) continue;
    // No chunk cache (the library's default keeps 1 MiB per open dataset): the readers read each
    // chunk once, a block of rows of every column at a time.
    Handle dapl(H5Pcreate(H5P_DATASET_ACCESS));
    H5Pset_chunk_cache(dapl.get(), 0, 0, 1.0);
    Handle d(check(H5Dopen2(r.group.get(), name.c_str(), dapl.get()), file, fmt::format("cannot open '{}/{}'", group, name)));
    Handle space(H5Dget_space(d.get()));
    hsize_t dims[1] = {0};
    EXO_THROW_UNLESS(H5Sget_simple_extent_ndims(space.get()) == 1, "{}: dataset '{}/{}': expected one dimension",
                     file.string(), group, name);
    H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    Handle type(H5Dget_type(d.get()));
    EXO_THROW_UNLESS(H5Tget_class(type.get()) == H5T_FLOAT, "{}: dataset '{}/{}': expected floating-point numbers",
                     file.string(), group, name);
    if (r.datasets.empty()) r.rows = dims[0];
    EXO_THROW_UNLESS(dims[0] == r.rows, "{}: dataset '{}/{}' has {} rows, expected {} (as '{}/{}')", file.string(),
                     group, name, dims[0], r.rows, group, r.names.front());
    r.units.push_back(readTextAttribute(d.get(), "unit", file, group + "/" + name).value_or("-"));
    r.names.push_back(name);
    r.datasets.push_back(std::move(d));
  }
  EXO_THROW_UNLESS(!r.names.empty() && r.names.front() == "t", "{}: group '{}': expected the dataset 't' first",
                   file.string(), group);
  return r;
}

/// Rows [first, first + n) of a 1-D dataset into `out`.
void readRows(hid_t dataset, std::size_t first, std::size_t n, double* out, const fs::path& file, const std::string& what) {
  Handle fileSpace(H5Dget_space(dataset));
  const hsize_t start[1] = {first}, count[1] = {n};
  H5Sselect_hyperslab(fileSpace.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  Handle memSpace(H5Screate_simple(1, count, nullptr));
  check(H5Dread(dataset, H5T_NATIVE_DOUBLE, memSpace.get(), fileSpace.get(), H5P_DEFAULT, out), file,
        "cannot read " + what);
}

/// One chunk of doubles as HDF5's shuffle filter leaves it (byte b of element i at b n + i) and,
/// with level > 0, deflated (zlib format, as HDF5's deflate filter stores it) into `out`.
void filterChunk(const std::vector<double>& values, int level, std::vector<unsigned char>& shuffled,
                 std::vector<unsigned char>& out) {
  const std::size_t n = values.size(), bytes = n * sizeof(double);
  const auto* src = reinterpret_cast<const unsigned char*>(values.data());
  if (level == 0) {
    out.assign(src, src + bytes);
    return;
  }
  shuffled.resize(bytes);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t b = 0; b < sizeof(double); ++b) shuffled[b * n + i] = src[i * sizeof(double) + b];
  uLongf size = compressBound(static_cast<uLong>(bytes));
  out.resize(size);
  EXO_DEMAND(compress2(out.data(), &size, shuffled.data(), static_cast<uLong>(bytes), level) == Z_OK,
             "zlib compress2 failed");
  out.resize(size);
}

/// Writes one run into its group, a chunk of rows at a time. The chunks are filtered (shuffled
/// and deflated) in the run's own thread and written as they are (H5Dwrite_chunk), so runs in
/// parallel threads compress in parallel and hold the library's lock only to write bytes.
class H5RunWriter : public RowSink {
 public:
  H5RunWriter(hid_t file, fs::path path, std::string group, long stride, double controlPeriod, CsvColumns columns,
              int level)
      : m_file(file), m_path(std::move(path)), m_group(std::move(group)), m_stride(stride),
        m_controlPeriod(controlPeriod), m_columns(std::move(columns)), m_level(level) {
    EXO_THROW_UNLESS(m_stride >= 1, "{}: output stride must be >= 1, got {}", m_path.string(), m_stride);
    EXO_THROW_UNLESS(m_level >= 0 && m_level <= 9, "{}: compression level must be in [0, 9], got {}", m_path.string(),
                     m_level);
  }

  void begin(const RunLayout& layout) override {
    m_layout = layout;
    m_specs = runColumnSpecs(layout, m_columns);
  }

  void add(const RunSample& s) override {
    if (s.k % m_stride != 0) return;
    if (m_buffer.empty()) createDatasets(s);
    for (std::size_t i = 0; i < m_specs.size(); ++i) m_buffer[i].push_back(columnValue(s, m_specs[i]));
    if (m_gains) {
      std::size_t i = m_specs.size();
      for (const ExoVector* g : {&s.gainK1, &s.gainK2, &s.gainK3})
        for (Eigen::Index j = 0; j < g->size(); ++j) m_buffer[i++].push_back((*g)[j]);
    }
    if (m_buffer.front().size() >= H5SeriesFile::kChunkRows) flush();
  }

  void finish() override {
    if (m_buffer.empty()) createDatasets(std::nullopt);
    flush();
    const auto lock = lockHdf5();
    writeNumberAttribute(m_groupId.get(), "rows", static_cast<double>(m_rows), m_path);
    writeNumberAttribute(m_groupId.get(), "stride", static_cast<double>(m_stride), m_path);
    writeNumberAttribute(m_groupId.get(), "control_period", m_controlPeriod, m_path);
    writeTextAttribute(m_groupId.get(), "run", m_layout.controller, m_path);
    m_datasets.clear();
    m_groupId.reset();
  }

  ~H5RunWriter() override {
    const auto lock = lockHdf5();
    m_datasets.clear();
    m_groupId.reset();
  }

 private:
  void createDatasets(const std::optional<RunSample>& first) {
    std::vector<std::pair<std::string, std::string>> columns;
    for (const auto& c : m_specs) columns.emplace_back(c.name, c.unit);
    m_gains = first && first->hasGains;
    if (m_gains)
      for (const auto& [prefix, unit] : {std::pair{"gain_k1", "N m"}, std::pair{"gain_k2", "N^0.5 m^0.5"},
                                         std::pair{"gain_k3", "-"}})
        for (const auto& j : m_layout.exoJoints) columns.emplace_back(fmt::format("{}_{}", prefix, j), unit);
    const auto lock = lockHdf5();
    m_groupId = createGroupPath(m_file, m_group, m_path);
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
    const hsize_t chunk[1] = {H5SeriesFile::kChunkRows};
    H5Pset_chunk(dcpl.get(), 1, chunk);
    if (m_level > 0) {  // the filters the chunks were put through (filterChunk), for the readers
      H5Pset_shuffle(dcpl.get());
      H5Pset_deflate(dcpl.get(), static_cast<unsigned>(m_level));
    }
    // No chunk cache: every chunk is written once, whole, by H5Dwrite_chunk.
    Handle dapl(H5Pcreate(H5P_DATASET_ACCESS));
    H5Pset_chunk_cache(dapl.get(), 0, 0, 1.0);
    const hsize_t zero[1] = {0}, unlimited[1] = {H5S_UNLIMITED};
    Handle space(H5Screate_simple(1, zero, unlimited));
    for (const auto& [name, unit] : columns) {
      Handle d(check(H5Dcreate2(m_groupId.get(), name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, dcpl.get(),
                                dapl.get()),
                     m_path, fmt::format("cannot create dataset '{}/{}'", m_group, name)));
      writeTextAttribute(d.get(), "unit", unit, m_path);
      m_datasets.push_back(std::move(d));
    }
    m_buffer.assign(columns.size(), {});
    for (auto& b : m_buffer) b.reserve(H5SeriesFile::kChunkRows);
  }

  /// Writes the buffered rows as one chunk per column: a whole chunk (kChunkRows) every time but
  /// the last, which is padded with zeros past the dataset's extent.
  void flush() {
    const std::size_t n = m_buffer.front().size();
    if (n == 0) return;
    static_assert(std::endian::native == std::endian::little, "the datasets are little-endian doubles");
    m_filtered.resize(m_buffer.size());
    for (std::size_t i = 0; i < m_buffer.size(); ++i) {
      m_buffer[i].resize(H5SeriesFile::kChunkRows, 0.0);
      filterChunk(m_buffer[i], m_level, m_shuffled, m_filtered[i]);
      m_buffer[i].clear();
    }
    const auto lock = lockHdf5();
    const hsize_t extent[1] = {m_rows + n}, offset[1] = {m_rows};
    for (std::size_t i = 0; i < m_datasets.size(); ++i) {
      const hid_t d = m_datasets[i].get();
      check(H5Dset_extent(d, extent), m_path, fmt::format("cannot extend a dataset of '{}'", m_group));
      check(H5Dwrite_chunk(d, H5P_DEFAULT, 0, offset, m_filtered[i].size(), m_filtered[i].data()), m_path,
            fmt::format("cannot write a dataset of '{}' (disk full?)", m_group));
    }
    m_rows += n;
  }

  hid_t m_file;
  fs::path m_path;
  std::string m_group;
  long m_stride;
  double m_controlPeriod;
  CsvColumns m_columns;
  int m_level;
  RunLayout m_layout;
  std::vector<RunColumnSpec> m_specs;
  bool m_gains{false};
  Handle m_groupId;
  std::vector<Handle> m_datasets;
  std::vector<std::vector<double>> m_buffer;
  std::vector<std::vector<unsigned char>> m_filtered;
  std::vector<unsigned char> m_shuffled;
  hsize_t m_rows{0};
};

}  // namespace

H5SeriesFile::H5SeriesFile(fs::path file) : m_path(std::move(file)) {
  const fs::path dir = m_path.has_parent_path() ? m_path.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(dir, ec);
  EXO_THROW_UNLESS(!ec, "{}: cannot create directory: {}", dir.string(), ec.message());
  m_tmp = temporaryPathFor(m_path);
  const auto lock = lockHdf5();
  // The 1.8 file format (HDF5 1.8 or newer reads it: h5py, MATLAB's h5read); the root lists its
  // groups in creation order.
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18);
  const Handle fcpl = orderedGroupList(H5P_FILE_CREATE);
  m_file = check(H5Fcreate(m_tmp.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), m_tmp, "cannot create (HDF5)");
  writeTextAttribute(m_file, "format", kSeriesFormat, m_tmp);
  writeTextAttribute(m_file, "exozero_version", kVersion, m_tmp);
}

H5SeriesFile::~H5SeriesFile() {
  if (m_file < 0) return;
  {
    const auto lock = lockHdf5();
    H5Fclose(m_file);
  }
  std::error_code ec;
  fs::remove(m_tmp, ec);
}

std::shared_ptr<RowSink> H5SeriesFile::runWriter(const std::string& group, long stride, double controlPeriod,
                                                 CsvColumns columns, int compression) {
  EXO_DEMAND(m_file >= 0, "H5SeriesFile::runWriter after commit");
  return std::make_shared<H5RunWriter>(m_file, m_path, group, stride, controlPeriod, std::move(columns), compression);
}

void H5SeriesFile::setAttribute(const std::string& path, const std::string& name, const std::string& text) {
  EXO_DEMAND(m_file >= 0, "H5SeriesFile::setAttribute after commit");
  const auto lock = lockHdf5();
  Handle obj(check(H5Oopen(m_file, objectPath(path).c_str(), H5P_DEFAULT), m_path, "no object '" + path + "'"));
  writeTextAttribute(obj.get(), name, text, m_path);
}

void H5SeriesFile::setAttribute(const std::string& path, const std::string& name, double value) {
  EXO_DEMAND(m_file >= 0, "H5SeriesFile::setAttribute after commit");
  const auto lock = lockHdf5();
  Handle obj(check(H5Oopen(m_file, objectPath(path).c_str(), H5P_DEFAULT), m_path, "no object '" + path + "'"));
  writeNumberAttribute(obj.get(), name, value, m_path);
}

void H5SeriesFile::copyGroup(const fs::path& source, const std::string& sourceGroup, const std::string& group) {
  EXO_DEMAND(m_file >= 0, "H5SeriesFile::copyGroup after commit");
  const auto lock = lockHdf5();
  Handle src = openFile(source);
  EXO_THROW_UNLESS(linkExists(src.get(), sourceGroup), "{}: no group '{}'", source.string(), sourceGroup);
  EXO_THROW_UNLESS(!linkExists(m_file, group), "{}: group '{}' written twice", m_path.string(), group);
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  check(H5Ocopy(src.get(), sourceGroup.c_str(), m_file, group.c_str(), H5P_DEFAULT, lcpl.get()), m_path,
        fmt::format("cannot copy '{}' of {} to '{}'", sourceGroup, source.string(), group));
}

void H5SeriesFile::commit() {
  EXO_DEMAND(m_file >= 0, "H5SeriesFile::commit twice");
  {
    const auto lock = lockHdf5();
    const herr_t flushed = H5Fflush(m_file, H5F_SCOPE_GLOBAL);
    const herr_t closed = H5Fclose(m_file);
    m_file = -1;
    if (flushed < 0 || closed < 0) {
      std::error_code ec;
      fs::remove(m_tmp, ec);
      EXO_THROW("{}: cannot write the HDF5 file (disk full?)", m_path.string());
    }
  }
  renameIntoPlace(m_tmp, m_path);
}

bool haveSeriesPart(const SeriesPart& part, const fs::path& merged) {
  if (fs::exists(part.file)) return true;
  if (!fs::exists(merged) || !h5Exists(merged, part.group)) return false;
  return h5TextAttribute(merged, part.group, "fingerprint").value_or("") == part.fingerprint;
}

std::uint64_t mergeSeriesParts(const fs::path& merged, const std::vector<SeriesPart>& parts,
                               const std::string& scenarioJson, const std::string& summaryJson) {
  H5SeriesFile out(merged);
  for (const SeriesPart& p : parts) {
    const bool own = fs::exists(p.file);
    const fs::path src = own ? p.file : merged;
    EXO_THROW_UNLESS(own || haveSeriesPart(p, merged), "{}: missing, and {} holds no group '{}' of this job",
                     p.file.string(), merged.string(), p.group);
    const std::string from = own ? "" : p.group;
    for (const std::string& run : h5Children(src, own ? "/" : p.group))
      out.copyGroup(src, from + "/" + run, p.group + "/" + run);
    out.setAttribute(p.group, "fingerprint", p.fingerprint);
    for (const auto& [k, v] : p.text) out.setAttribute(p.group, k, v);
  }
  out.setAttribute("/", "scenario", scenarioJson);
  out.setAttribute("/", "summary", summaryJson);
  out.commit();
  for (const SeriesPart& p : parts) {
    std::error_code ec;
    fs::remove(p.file, ec);
  }
  return fs::file_size(merged);
}

std::vector<std::string> h5Children(const fs::path& file, const std::string& group) {
  const auto lock = lockHdf5();
  Handle f = openFile(file);
  EXO_THROW_UNLESS(linkExists(f.get(), group), "{}: no group '{}'", file.string(), group);
  Handle g(check(H5Gopen2(f.get(), objectPath(group).c_str(), H5P_DEFAULT), file, "'" + group + "' is not a group"));
  return childNames(g.get(), file, group);
}

bool h5Exists(const fs::path& file, const std::string& path) {
  const auto lock = lockHdf5();
  Handle f = openFile(file);
  return linkExists(f.get(), path);
}

std::optional<std::string> h5TextAttribute(const fs::path& file, const std::string& path, const std::string& name) {
  const auto lock = lockHdf5();
  Handle f = openFile(file);
  EXO_THROW_UNLESS(linkExists(f.get(), path), "{}: no object '{}'", file.string(), path);
  Handle obj(check(H5Oopen(f.get(), objectPath(path).c_str(), H5P_DEFAULT), file, "cannot open '" + path + "'"));
  return readTextAttribute(obj.get(), name, file, objectPath(path));
}

std::vector<RunColumn> readH5Columns(const fs::path& file, const std::string& group) {
  const auto lock = lockHdf5();
  const OpenRun r = openRun(file, group);
  std::vector<RunColumn> out;
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    RunColumn c{r.names[i], r.units[i], std::vector<double>(r.rows)};
    if (r.rows > 0) readRows(r.datasets[i].get(), 0, r.rows, c.values.data(), file, group + "/" + r.names[i]);
    out.push_back(std::move(c));
  }
  return out;
}

CsvTable readH5Table(const fs::path& file, const std::string& group, const std::function<bool(std::size_t, double)>& keep) {
  const auto lock = lockHdf5();
  const OpenRun r = openRun(file, group);
  CsvTable out;
  for (std::size_t i = 0; i < r.names.size(); ++i) out.header.push_back(fmt::format("{} [{}]", r.names[i], r.units[i]));
  out.totalRows = r.rows;
  // A block of rows of every column at a time: memory bounded by the block, not the run.
  const std::size_t block = H5SeriesFile::kChunkRows;
  std::vector<std::vector<double>> cols(r.names.size(), std::vector<double>(block));
  for (std::size_t first = 0; first < r.rows; first += block) {
    const std::size_t n = std::min(block, r.rows - first);
    for (std::size_t i = 0; i < r.names.size(); ++i)
      readRows(r.datasets[i].get(), first, n, cols[i].data(), file, group + "/" + r.names[i]);
    for (std::size_t k = 0; k < n; ++k) {
      if (keep && !keep(first + k, cols[0][k])) continue;
      std::vector<double> row(r.names.size());
      for (std::size_t i = 0; i < r.names.size(); ++i) row[i] = cols[i][k];
      out.rows.push_back(std::move(row));
      if (keep) out.index.push_back(first + k);
    }
  }
  return out;
}

CsvScan scanH5Table(const fs::path& file, const std::string& group) {
  const auto lock = lockHdf5();
  const OpenRun r = openRun(file, group);
  CsvScan out;
  for (std::size_t i = 0; i < r.names.size(); ++i) out.header.push_back(fmt::format("{} [{}]", r.names[i], r.units[i]));
  out.rows = r.rows;
  if (r.rows > 0) readRows(r.datasets[0].get(), r.rows - 1, 1, &out.lastFirst, file, group + "/t");
  return out;
}

fs::path runTableSource(const fs::path& dir, const std::string& name) {
  const fs::path csv = dir / (name + ".csv");
  if (fs::exists(csv)) return csv;
  const fs::path h5 = dir / kSeriesFile;
  EXO_THROW_UNLESS(fs::exists(h5), "{}: missing, and no {} beside it (expected the time series of '{}')", csv.string(),
                   kSeriesFile, name);
  return h5;
}

CsvTable readRunTable(const fs::path& dir, const std::string& name, const std::function<bool(std::size_t, double)>& keep) {
  const fs::path src = runTableSource(dir, name);
  if (src.extension() == ".csv") return keep ? readCsvTable(src, keep) : readCsvTable(src);
  return readH5Table(src, name, keep);
}

CsvScan scanRunTable(const fs::path& dir, const std::string& name) {
  const fs::path src = runTableSource(dir, name);
  return src.extension() == ".csv" ? scanCsv(src) : scanH5Table(src, name);
}

}  // namespace exo::scenarios
