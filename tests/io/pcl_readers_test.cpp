// SPDX-License-Identifier: MIT
// Why the tools read PCD/PLY with asee::io and not pcl::io: both readers, each in a forked child
// (a crash is a signal, a hang an alarm), on the readers' fuzz seeds, the real files in
// ASEE_DATA_DIR and hostile files made here. PclReaders.Measure* prints the table of
// docs/io.md; PclReaders.OursRefuses* fails if our reader ever accepts a hostile file, and
// records what PCL 1.13 does with it. ASEE_PCL_HOSTILE_DIR=<dir> also writes the hostile files
// there (for an ASan build of PCL's side).
#include <asee/io/cloud_file.hpp>

#include "io/io_test_util.hpp"
#include "support/data_dir.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/pcl_config.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace asee::io::test::pcl_readers {  // one namespace a file: the test binary is one unity TU
namespace fs = std::filesystem;
namespace {

// ---- running a reader in a child -----------------------------------------------------------
enum class Kind : std::int32_t { kOk, kError, kThrow, kCrash, kHang };

struct Outcome {
  Kind kind = Kind::kError;
  std::string detail;  ///< our error, PCL's first stderr line, the exception, the signal
  std::uint64_t width = 0, height = 0;
  std::vector<Eigen::Vector3f> points;
};

Outcome outcome(Kind kind, std::string detail = {}, std::uint64_t width = 0, std::uint64_t height = 0) {
  Outcome o;
  o.kind = kind;
  o.detail = std::move(detail);
  o.width = width;
  o.height = height;
  return o;
}

constexpr unsigned kHangSeconds = 10;
// A child may allocate at most this much: a hostile count must not push the shared machine into
// the OOM killer; an allocation past it fails as std::bad_alloc (what a tool would see first).
constexpr rlim_t kChildAddressSpaceBytes = rlim_t(4) << 30;

void put(std::string& s, const void* p, std::size_t n) { s.append(static_cast<const char*>(p), n); }

std::string serialize(const Outcome& o) {
  std::string s;
  const std::uint64_t len = o.detail.size(), n = o.points.size();
  put(s, &o.kind, sizeof o.kind);
  put(s, &len, sizeof len);
  s += o.detail;
  put(s, &o.width, sizeof o.width);
  put(s, &o.height, sizeof o.height);
  put(s, &n, sizeof n);
  if (n > 0) put(s, o.points.data(), n * sizeof(Eigen::Vector3f));
  return s;
}

bool deserialize(const std::string& s, Outcome& o) {
  std::size_t at = 0;
  auto get = [&](void* p, std::size_t n) {
    if (n > s.size() - at) return false;
    std::memcpy(p, s.data() + at, n);
    at += n;
    return true;
  };
  std::uint64_t len = 0, n = 0;
  if (!get(&o.kind, sizeof o.kind) || !get(&len, sizeof len) || len > s.size() - at) return false;
  o.detail = s.substr(at, len);
  at += len;
  if (!get(&o.width, sizeof o.width) || !get(&o.height, sizeof o.height) || !get(&n, sizeof n)) return false;
  if (n > (s.size() - at) / sizeof(Eigen::Vector3f)) return false;
  o.points.resize(n);
  return n == 0 || get(o.points.data(), n * sizeof(Eigen::Vector3f));
}

std::string first_line_of(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line))
    if (!line.empty()) return line;
  return {};
}

/// Runs `read` in a forked child with an alarm and an address-space cap; its stderr goes to a file
/// whose first line becomes the detail of an error.
Outcome run_isolated(const std::function<Outcome()>& read, const std::string& stderr_path) {
  int fd[2];
  if (::pipe(fd) != 0) return outcome(Kind::kCrash, "pipe failed");
  std::cout.flush();
  std::cerr.flush();
  const pid_t pid = ::fork();
  if (pid < 0) return outcome(Kind::kCrash, "fork failed");
  if (pid == 0) {
    ::close(fd[0]);
    if (std::FILE* e = std::freopen(stderr_path.c_str(), "w", stderr)) (void)e;
    const rlimit cap{kChildAddressSpaceBytes, kChildAddressSpaceBytes};
    ::setrlimit(RLIMIT_AS, &cap);
    ::alarm(kHangSeconds);
    Outcome o;
    try {
      o = read();
    } catch (const std::exception& ex) {
      o = outcome(Kind::kThrow, std::string("throws ") + ex.what());
    } catch (...) {
      o = outcome(Kind::kThrow, "throws a non-std exception");
    }
    std::fflush(stderr);
    if (o.kind == Kind::kError && o.detail.empty()) o.detail = first_line_of(stderr_path);
    const std::string s = serialize(o);
    for (std::size_t at = 0; at < s.size();) {
      const ssize_t w = ::write(fd[1], s.data() + at, s.size() - at);
      if (w <= 0) ::_exit(3);
      at += static_cast<std::size_t>(w);
    }
    ::_exit(0);
  }
  ::close(fd[1]);
  std::string s;
  char buf[1 << 16];
  for (ssize_t r; (r = ::read(fd[0], buf, sizeof buf)) != 0;) {
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) break;
    s.append(buf, static_cast<std::size_t>(r));
  }
  ::close(fd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    if (sig == SIGALRM) return outcome(Kind::kHang, "no answer in " + std::to_string(kHangSeconds) + " s");
    return outcome(Kind::kCrash, std::string("signal ") + std::to_string(sig) + " (" + ::strsignal(sig) + ")");
  }
  Outcome o;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !deserialize(s, o))
    return outcome(Kind::kCrash, "child exited with status " + std::to_string(WEXITSTATUS(status)));
  return o;
}

// ---- the readers, as a tool would call them ----------------------------------------------------
Outcome ours(const std::string& path) {
  CloudData c;
  const ReadResult r = read_cloud_file(path, c);
  if (!r.ok) return outcome(Kind::kError, r.error);
  Outcome o = outcome(Kind::kOk, {}, c.width, c.height);
  o.points = std::move(c.points);
  return o;
}

bool is_ply(const std::string& path) { return lower_extension(path) == ".ply"; }

/// PCL's reader into pcl::PCLPointCloud2 (what a tool that keeps every field gets). Success with
/// a data block that does not hold width x height records is a misread: "ok, but ...".
Outcome pcl_blob(const std::string& path) {
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  pcl::PCLPointCloud2 c;
  pcl::PLYReader ply;
  const int rc = is_ply(path) ? ply.read(path, c) : pcl::io::loadPCDFile(path, c);
  if (rc < 0) return outcome(Kind::kError);
  Outcome o = outcome(Kind::kOk, {}, c.width, c.height);
  const std::uint64_t need = std::uint64_t(c.width) * c.height * c.point_step;
  if (c.data.size() != need)
    o.detail = "data " + std::to_string(c.data.size()) + " B for " + std::to_string(c.width) + " x " +
               std::to_string(c.height) + " records of " + std::to_string(c.point_step) + " B";
  return o;
}

/// PCL's reader into pcl::PointCloud<pcl::PointXYZ> (what a tool that wants xyz gets).
Outcome pcl_xyz(const std::string& path) {
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  pcl::PointCloud<pcl::PointXYZ> c;
  pcl::PLYReader ply;
  const int rc = is_ply(path) ? ply.read(path, c) : pcl::io::loadPCDFile(path, c);
  if (rc < 0) return outcome(Kind::kError);
  Outcome o = outcome(Kind::kOk, {}, c.width, c.height);
  o.points.reserve(c.size());
  for (const pcl::PointXYZ& q : c.points) o.points.emplace_back(q.x, q.y, q.z);
  if (o.points.size() != std::uint64_t(c.width) * c.height)
    o.detail = std::to_string(o.points.size()) + " points for " + std::to_string(c.width) + " x " +
               std::to_string(c.height);
  return o;
}

std::string show(const Outcome& o) {
  static const char* kNames[] = {"ok", "error", "exception", "CRASH", "HANG"};
  std::string s = kNames[static_cast<int>(o.kind)];
  if (o.kind == Kind::kOk) s += " " + std::to_string(o.width) + "x" + std::to_string(o.height);
  if (!o.detail.empty()) s += (o.kind == Kind::kOk ? ", but " : ": ") + o.detail;
  for (char& ch : s)
    if (ch == '|') ch = '/';  // a markdown table cell
  return s;
}

/// "yes", "NO (...)" or "-" when not both read the file.
std::string agreement(const Outcome& a, const Outcome& b) {
  if (a.kind != Kind::kOk || b.kind != Kind::kOk) return "-";
  if (a.width != b.width || a.height != b.height) return "NO (layout)";
  if (a.points.size() != b.points.size()) return "NO (count)";
  return same_points(a.points, b.points) ? "yes" : "NO (coordinates)";
}

// ---- the files ------------------------------------------------------------------------------
struct Row {
  std::string name;
  Outcome ours, blob, xyz;
};

class Files {
 public:
  Files() : dir_(fs::temp_directory_path() / ("asee_pcl_readers_" + std::to_string(::getpid()))) {
    fs::create_directories(dir_);
  }
  ~Files() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const Bytes& b) const {
    const std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<long>(b.size()));
    return p;
  }
  Row measure(const std::string& name, const std::string& path) const {
    const std::string err = (dir_ / "stderr.txt").string();
    Row r{name, run_isolated([&] { return ours(path); }, err), run_isolated([&] { return pcl_blob(path); }, err),
          run_isolated([&] { return pcl_xyz(path); }, err)};
    for (Outcome* o : {&r.ours, &r.blob, &r.xyz})  // the table names the file, not the temporary path
      for (std::size_t at; (at = o->detail.find(path)) != std::string::npos;) o->detail.replace(at, path.size(), name);
    return r;
  }

 private:
  fs::path dir_;
};

std::string header_pcd(const std::string& data, std::size_t width, std::size_t height, std::size_t points) {
  return "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " + std::to_string(width) +
         "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) +
         "\nDATA " + data + "\n";
}

Bytes xyz_records(const std::vector<Eigen::Vector3f>& p) {
  Bytes b;
  for (const auto& q : p)
    for (int c = 0; c < 3; ++c) append_le<float>(b, q[c]);
  return b;
}

/// A binary_compressed xyz PCD of the points, whose LZF block holds only the first `raw_bytes` of
/// the field arrays (all of them when 0) and whose compressed size word may lie (when non-zero).
Bytes compressed_pcd(const std::vector<Eigen::Vector3f>& p, std::size_t raw_bytes, std::uint32_t comp_word = 0) {
  Bytes raw;
  for (int c = 0; c < 3; ++c)
    for (const auto& q : p) append_le<float>(raw, q[c]);
  if (raw_bytes > 0) raw.resize(raw_bytes);
  const Bytes comp = lzf_compress(raw);
  Bytes b = bytes(header_pcd("binary_compressed", p.size(), 1, p.size()));
  append_le<std::uint32_t>(b, comp_word != 0 ? comp_word : static_cast<std::uint32_t>(comp.size()));
  append_le<std::uint32_t>(b, static_cast<std::uint32_t>(raw.size()));
  b.insert(b.end(), comp.begin(), comp.end());
  return b;
}

Bytes binary_ply(const std::vector<Eigen::Vector3f>& p, std::uint64_t declared, const std::string& before = {},
                 const Bytes& before_data = {}) {
  Bytes b = bytes("ply\nformat binary_little_endian 1.0\n" + before + "element vertex " + std::to_string(declared) +
                  "\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  b.insert(b.end(), before_data.begin(), before_data.end());
  const Bytes r = xyz_records(p);
  b.insert(b.end(), r.begin(), r.end());
  return b;
}

struct Hostile {
  const char* name;     ///< file name (its extension picks the readers)
  const char* ours;     ///< a part of our reader's error
  Bytes bytes;
  bool pcl_misbehaves;  ///< PCL 1.13 gives no clean error on it (crash, exception or success)
  std::vector<Eigen::Vector3f> written = {};  ///< the points the file really holds, if any
};

/// Classic hostile files, a few hundred bytes each. Every one is refused by asee::io.
std::vector<Hostile> hostile_files() {
  const auto p = random_points(12, 7);
  const Bytes rec = xyz_records(p);
  auto with = [](std::string head, const Bytes& body) {
    Bytes b = bytes(head);
    b.insert(b.end(), body.begin(), body.end());
    return b;
  };
  std::string ascii5;
  for (std::size_t i = 0; i < 5; ++i) ascii5 += "0.1 0.2 0.3\n";
  Bytes truncated = binary_ply(p, 12);
  truncated.resize(truncated.size() - 5 * 12 - 2);  // 6 whole vertices and 10 bytes of a 7th
  Bytes huge_list;  // one face whose list claims 2^32 - 1 indices, before 12 honest vertices
  append_le<std::uint32_t>(huge_list, 0xffffffffu);
  // COUNT 2^29 of an 8-byte field makes a record 4 GiB + 12 B: PCL's 32-bit record size wraps
  // to 12 B, which the 144 data bytes satisfy, and its reader then walks far past them.
  const std::string wrap_head =
      "VERSION 0.7\nFIELDS x y z pad\nSIZE 4 4 4 8\nTYPE F F F F\nCOUNT 1 1 1 536870912\nWIDTH 12\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 12\nDATA binary\n";
  return {
      {"pcd_points_beyond_data.pcd", "binary data truncated", with(header_pcd("binary", 1000, 1, 1000), rec), false},
      {"pcd_huge_points_binary.pcd", "binary data truncated",
       with(header_pcd("binary", 4000000000u, 1, 4000000000u), rec), true},
      {"pcd_ascii_fewer_lines.pcd", "ascii data has 5 points, header says 12",
       bytes(header_pcd("ascii", 12, 1, 12) + ascii5), false},
      {"pcd_width_height_not_points.pcd", "does not match POINTS", with(header_pcd("binary", 4, 3, 10), rec), false},
      {"pcd_field_count_wraps_point_step.pcd", "binary data truncated: 12 points of 4294967308 bytes",
       with(wrap_head, rec), true},
      {"pcd_compressed_raw_size_too_small.pcd", "uncompressed size 24 does not match", compressed_pcd(p, 24), true,
       p},
      {"pcd_compressed_size_beyond_file.pcd", "compressed bytes declared", compressed_pcd(p, 0, 1u << 30), false},
      {"ply_huge_vertex_count.ply", "vertex data truncated", binary_ply(p, 4000000000u), true},
      {"ply_truncated_binary.ply", "vertex data truncated or malformed at vertex 6 of 12", truncated, false},
      {"ply_huge_list_count.ply", "data truncated or malformed in element 'face'",
       binary_ply(p, 12, "element face 1\nproperty list uint uint vertex_indices\n", huge_list), false},
  };
}

/// The readers' fuzz seeds (tests/fuzz/make_corpus.py): selector byte 1 = PCD, 2 = PLY, > 3 = all
/// readers; the rest of the seed is the file.
std::vector<std::pair<std::string, Bytes>> corpus_files() {
  std::vector<std::pair<std::string, Bytes>> out;
  const fs::path dir = fs::path(ASEE_SOURCE_DIR) / "tests/fuzz/corpus/fuzz_readers";
  std::vector<fs::path> seeds;
  for (const auto& e : fs::directory_iterator(dir)) seeds.push_back(e.path());
  std::sort(seeds.begin(), seeds.end());
  for (const fs::path& s : seeds) {
    std::ifstream f(s, std::ios::binary);
    const Bytes b((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (b.empty()) continue;
    const Bytes body(b.begin() + 1, b.end());
    const std::string name = "corpus_" + s.filename().string();
    if (b[0] == 1 || b[0] > 3) out.emplace_back(name + ".pcd", body);
    if (b[0] == 2 || b[0] > 3) out.emplace_back(name + ".ply", body);
  }
  return out;
}

void print_row(const Row& r, const std::string& last) {
  std::cout << "| " << r.name << " | " << show(r.ours) << " | " << show(r.blob) << " | " << show(r.xyz) << " | "
            << last << " |\n";
}

void print_header(const char* last) {
  std::cout << "| file | asee::io | PCL into PCLPointCloud2 | PCL into PointCloud<PointXYZ> | " << last << " |\n"
            << "|---|---|---|---|---|\n";
}

// ---- the tests ------------------------------------------------------------------------------
TEST(PclReaders, MeasureCorpusAndRealData) {
  const Files files;
  std::cout << "PCL " << PCL_VERSION_PRETTY << "\n";
  print_header("xyz agree");
  for (const auto& [name, b] : corpus_files()) {
    const Row r = files.measure(name, files.write(name, b));
    print_row(r, agreement(r.ours, r.xyz));
    // A valid seed that both read must read the same (seeds PCL refuses are PCL's business).
    if (r.ours.kind == Kind::kOk && r.xyz.kind == Kind::kOk) {
      EXPECT_EQ(agreement(r.ours, r.xyz), "yes") << name;
    }
  }
  const auto data = asee_data_dir();
  if (!data) {
    std::cout << "(ASEE_DATA_DIR not set: real files not measured)\n";
    return;
  }
  std::vector<fs::path> real;
  for (const auto& e : fs::recursive_directory_iterator(*data)) {
    const std::string ext = lower_extension(e.path().string());
    if (e.is_regular_file() && (ext == ".pcd" || ext == ".ply")) real.push_back(e.path());
  }
  std::sort(real.begin(), real.end());
  for (const fs::path& p : real) {
    const Row r = files.measure(fs::relative(p, *data).string(), p.string());
    print_row(r, agreement(r.ours, r.xyz));
    EXPECT_EQ(r.ours.kind, Kind::kOk) << r.name << ": " << r.ours.detail;
    EXPECT_EQ(agreement(r.ours, r.xyz), "yes") << r.name;
  }
}

void keep_copy(const Hostile& h) {
  const char* keep = std::getenv("ASEE_PCL_HOSTILE_DIR");
  if (keep == nullptr || *keep == '\0') return;
  fs::create_directories(keep);
  std::ofstream(fs::path(keep) / h.name, std::ios::binary)
      .write(reinterpret_cast<const char*>(h.bytes.data()), static_cast<long>(h.bytes.size()));
}

// Measured with Debian's PCL 1.13.0 (Release, x86-64; AddressSanitizer on a small program calling
// the same two functions), the files PCL mishandles:
//   pcd_field_count_wraps_point_step  SIGSEGV (a READ in pcl::PCDReader::readBodyBinary)
//   pcd_compressed_raw_size_too_small returns 0 and 12 points from 24 bytes of data: 12 x 1 records
//                                     of 12 B in a 24 B block; ASan: heap-buffer-overflow READ in
//                                     readBodyBinary; the points past x of the sixth are garbage
//   pcd_huge_points_binary,           throw std::bad_alloc (they ask for 48 GB before looking at
//   ply_huge_vertex_count             the file's size; a tool without a try block terminates)
// PCL refuses the other hostile files with an error, as asee::io does.
TEST(PclReaders, OursRefusesEveryHostileFile) {
  const Files files;
  print_header("PCL's xyz = the points the file holds");
  for (const Hostile& h : hostile_files()) {
    keep_copy(h);
    const Row r = files.measure(h.name, files.write(h.name, h.bytes));
    Outcome written = outcome(Kind::kOk, {}, h.written.size(), 1);
    written.points = h.written;
    print_row(r, h.written.empty() ? "-" : agreement(written, r.xyz));
    EXPECT_EQ(r.ours.kind, Kind::kError) << h.name << ": asee::io must refuse it";
    EXPECT_NE(r.ours.detail.find(h.ours), std::string::npos) << h.name << ": " << r.ours.detail;
    if (!h.pcl_misbehaves) continue;
#if PCL_MAJOR_VERSION == 1 && PCL_MINOR_VERSION == 13
    // The reason the tools keep asee::io: no clean error from PCL on these (see docs/io.md).
    EXPECT_NE(r.blob.kind, Kind::kError) << h.name << ": PCL now refuses it; re-measure docs/io.md";
    EXPECT_NE(r.xyz.kind, Kind::kError) << h.name << ": PCL now refuses it; re-measure docs/io.md";
#else
    std::cout << h.name << ": measured on PCL 1.13 only; this PCL gives " << show(r.xyz) << "\n";
#endif
  }
}

}  // namespace
}  // namespace asee::io::test::pcl_readers
