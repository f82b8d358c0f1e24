#include "lidarwx/sim/point_cloud.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace lidarwx::sim {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trim(const std::string& s) {
  const char* ws = " \t\r\n";
  const std::size_t b = s.find_first_not_of(ws);
  if (b == std::string::npos) {
    return "";
  }
  return s.substr(b, s.find_last_not_of(ws) - b + 1);
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) {
    out.push_back(trim(field));
  }
  if (!line.empty() && line.back() == sep) {
    out.emplace_back();
  }
  return out;
}

std::vector<std::string> split_ws(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  std::string token;
  while (in >> token) {
    out.push_back(token);
  }
  return out;
}

bool parse_number(const std::string& text, double* value) {
  if (text.empty()) {
    return false;
  }
  errno = 0;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && errno != ERANGE;
}

bool read_file(const std::string& path, std::string* bytes, std::string* error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    *error = path + ": is a directory";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": " + std::strerror(errno != 0 ? errno : ENOENT);
    return false;
  }
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) {
    *error = path + ": read error";
    return false;
  }
  *bytes = s.str();
  return true;
}

void add_point(PointCloud* cloud, double x, double y, double z, double intensity) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
    ++cloud->non_finite;
    return;
  }
  cloud->points.push_back({x, y, z, std::isfinite(intensity) ? intensity : 0.0});
}

// KITTI velodyne scans: float32 x, y, z, reflectance (0..1), little-endian, no header.
bool parse_kitti(const std::string& path, const std::string& bytes, PointCloud* cloud,
                 std::string* error) {
  if (bytes.size() % 16U != 0U) {
    *error = path + ": KITTI .bin size " + std::to_string(bytes.size()) +
             " bytes is not a multiple of 16 (float32 x, y, z, reflectance per point)";
    return false;
  }
  const std::size_t n = bytes.size() / 16U;
  cloud->points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    float v[4];
    std::memcpy(v, bytes.data() + 16U * i, sizeof v);  // host is little-endian (x86, aarch64)
    add_point(cloud, v[0], v[1], v[2], v[3]);
  }
  return true;
}

/// Column index of the first of `names` in `columns`, or -1.
int find_column(const std::vector<std::string>& columns, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    const auto it = std::find(columns.begin(), columns.end(), name);
    if (it != columns.end()) {
      return static_cast<int>(it - columns.begin());
    }
  }
  return -1;
}

constexpr std::initializer_list<const char*> kIntensityNames = {"intensity", "reflectance",
                                                                 "reflectivity", "i"};

bool parse_csv(const std::string& path, const std::string& bytes, PointCloud* cloud,
               std::string* error) {
  std::istringstream in(bytes);
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::string> columns;
  while (columns.empty() && std::getline(in, line)) {
    ++line_no;
    if (!trim(line).empty()) {
      columns = split(lower(trim(line)), ',');
    }
  }
  if (columns.empty()) {
    *error = path + ": empty CSV (expected a header naming x,y,z,intensity)";
    return false;
  }
  const int idx[4] = {find_column(columns, {"x"}), find_column(columns, {"y"}),
                      find_column(columns, {"z"}), find_column(columns, kIntensityNames)};
  const char* names[4] = {"x", "y", "z", "intensity"};
  for (int k = 0; k < 4; ++k) {
    if (idx[k] < 0) {
      *error = path + ": line " + std::to_string(line_no) + ": the header has no column '" +
               names[k] + "' (required: x,y,z,intensity)";
      return false;
    }
  }
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) {
      continue;
    }
    const std::vector<std::string> fields = split(line, ',');
    double v[4];
    for (int k = 0; k < 4; ++k) {
      const auto c = static_cast<std::size_t>(idx[k]);
      if (c >= fields.size()) {
        *error = path + ": line " + std::to_string(line_no) + ": " +
                 std::to_string(fields.size()) + " fields, the header names " +
                 std::to_string(columns.size());
        return false;
      }
      if (!parse_number(fields[c], &v[k])) {
        *error = path + ": line " + std::to_string(line_no) + ": '" + fields[c] + "' in column " +
                 names[k] + " is not a number";
        return false;
      }
    }
    add_point(cloud, v[0], v[1], v[2], v[3]);
  }
  return true;
}

// PCD v0.7 (pointclouds.org/documentation/tutorials/pcd_file_format.html).
struct PcdField {
  std::string name;
  std::size_t size = 4;
  char type = 'F';
  std::size_t count = 1;
  std::size_t offset = 0;  ///< bytes into a binary record
  std::size_t token = 0;   ///< first token in an ASCII line
};

double read_binary(const char* p, const PcdField& f) {
  auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  };
  switch (f.type) {
    case 'F': return f.size == 8 ? get(double{}) : get(float{});
    case 'U':
      return f.size == 1 ? get(std::uint8_t{}) : f.size == 2 ? get(std::uint16_t{})
             : f.size == 4 ? get(std::uint32_t{}) : get(std::uint64_t{});
    default:
      return f.size == 1 ? get(std::int8_t{}) : f.size == 2 ? get(std::int16_t{})
             : f.size == 4 ? get(std::int32_t{}) : get(std::int64_t{});
  }
}

bool parse_pcd(const std::string& path, const std::string& bytes, PointCloud* cloud,
               std::string* error) {
  auto fail = [&](const std::string& reason) {
    *error = path + ": PCD " + reason;
    return false;
  };
  std::vector<std::string> names;
  std::vector<std::string> sizes;
  std::vector<std::string> types;
  std::vector<std::string> counts;
  double width = -1.0;
  double height = -1.0;
  double points = -1.0;
  std::string data;
  std::size_t pos = 0;
  std::size_t line_no = 0;
  while (data.empty()) {
    if (pos >= bytes.size()) {
      return fail("header has no DATA line");
    }
    std::size_t end = bytes.find('\n', pos);
    end = end == std::string::npos ? bytes.size() : end;
    const std::string line = trim(bytes.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty() || line[0] == '#') {
      continue;
    }
    std::vector<std::string> t = split_ws(line);
    const std::string key = lower(t[0]);
    t.erase(t.begin());
    double number = 0.0;
    if (key == "fields") {
      names = t;
      for (auto& n : names) n = lower(n);
    } else if (key == "size") {
      sizes = t;
    } else if (key == "type") {
      types = t;
    } else if (key == "count") {
      counts = t;
    } else if (key == "width" || key == "height" || key == "points") {
      if (t.size() != 1 || !parse_number(t[0], &number) || number < 0.0) {
        return fail("line " + std::to_string(line_no) + ": " + t[0] + " needs one count");
      }
      (key == "width" ? width : key == "height" ? height : points) = number;
    } else if (key == "data") {
      data = t.empty() ? std::string("?") : lower(t[0]);
    } else if (key != "version" && key != "viewpoint") {
      return fail("line " + std::to_string(line_no) + ": unknown header line '" + t[0] + "'");
    }
  }
  if (names.empty()) return fail("header is missing FIELDS");
  if (sizes.empty()) return fail("header is missing SIZE");
  if (types.empty()) return fail("header is missing TYPE");
  if (counts.empty()) counts.assign(names.size(), "1");
  if (points < 0.0) {
    if (width < 0.0) return fail("header is missing POINTS (and WIDTH)");
    points = width * (height < 0.0 ? 1.0 : height);
  }
  if (sizes.size() != names.size() || types.size() != names.size() ||
      counts.size() != names.size()) {
    return fail("header: FIELDS, SIZE, TYPE and COUNT differ in length");
  }
  std::vector<PcdField> fields(names.size());
  std::size_t record = 0;
  std::size_t tokens = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    PcdField& f = fields[i];
    double size = 0.0;
    double count = 0.0;
    if (!parse_number(sizes[i], &size) || !parse_number(counts[i], &count) || count < 1.0 ||
        types[i].size() != 1) {
      return fail("header: bad SIZE, TYPE or COUNT of field " + names[i]);
    }
    f.name = names[i];
    f.size = static_cast<std::size_t>(size);
    f.type = static_cast<char>(std::toupper(static_cast<unsigned char>(types[i][0])));
    f.count = static_cast<std::size_t>(count);
    const bool ok_size = f.type == 'F' ? (f.size == 4 || f.size == 8)
                                       : (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8);
    if ((f.type != 'F' && f.type != 'U' && f.type != 'I') || !ok_size) {
      return fail("header: field " + f.name + " has unsupported TYPE " + types[i] + " SIZE " +
                  sizes[i]);
    }
    f.offset = record;
    f.token = tokens;
    record += f.size * f.count;
    tokens += f.count;
  }
  const int idx[4] = {find_column(names, {"x"}), find_column(names, {"y"}),
                      find_column(names, {"z"}), find_column(names, kIntensityNames)};
  const char* required[4] = {"x", "y", "z", "intensity"};
  for (int k = 0; k < 4; ++k) {
    if (idx[k] < 0) {
      return fail(std::string("header: FIELDS has no ") + required[k] +
                  " (required: x y z intensity)");
    }
  }
  const auto n = static_cast<std::size_t>(points);
  if (data == "binary_compressed") {
    return fail("DATA binary_compressed is not supported: convert it first, e.g. "
                "pcl_convert_pcd_ascii_binary IN OUT 1 (binary)");
  }
  if (data == "binary") {
    const std::size_t have = bytes.size() - std::min(pos, bytes.size());
    if (have < n * record) {
      return fail("binary data holds " + std::to_string(have) + " bytes, POINTS " +
                  std::to_string(n) + " needs " + std::to_string(n * record));
    }
    cloud->points.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const char* r = bytes.data() + pos + i * record;
      double v[4];
      for (int k = 0; k < 4; ++k) {
        const PcdField& f = fields[static_cast<std::size_t>(idx[k])];
        v[k] = read_binary(r + f.offset, f);
      }
      add_point(cloud, v[0], v[1], v[2], v[3]);
    }
    return true;
  }
  if (data != "ascii") {
    return fail("DATA '" + data + "' is not ascii, binary or binary_compressed");
  }
  std::istringstream in(bytes.substr(std::min(pos, bytes.size())));
  std::string line;
  std::size_t read = 0;
  while (read < n && std::getline(in, line)) {
    ++line_no;
    const std::vector<std::string> t = split_ws(line);
    if (t.empty()) {
      continue;
    }
    if (t.size() < tokens) {
      return fail("line " + std::to_string(line_no) + ": " + std::to_string(t.size()) +
                  " values, FIELDS and COUNT need " + std::to_string(tokens));
    }
    double v[4];
    for (int k = 0; k < 4; ++k) {
      const PcdField& f = fields[static_cast<std::size_t>(idx[k])];
      const std::string& text = t[f.token];
      const std::string l = lower(text);
      if (l == "nan" || l == "-nan") {
        v[k] = std::nan("");
      } else if (!parse_number(text, &v[k])) {
        return fail("line " + std::to_string(line_no) + ": '" + text + "' in field " + f.name +
                    " is not a number");
      }
    }
    add_point(cloud, v[0], v[1], v[2], v[3]);
    ++read;
  }
  if (read < n) {
    return fail("ASCII data holds " + std::to_string(read) + " points, POINTS says " +
                std::to_string(n));
  }
  return true;
}

}  // namespace

bool cloud_format_from_path(const std::string& path, CloudFormat* format) {
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  if (ext == ".bin") {
    *format = CloudFormat::kitti_bin;
  } else if (ext == ".csv") {
    *format = CloudFormat::csv;
  } else if (ext == ".pcd") {
    *format = CloudFormat::pcd;
  } else {
    return false;
  }
  return true;
}

bool read_point_cloud(const std::string& path, PointCloud* cloud, std::string* error) {
  *cloud = PointCloud{};
  if (!cloud_format_from_path(path, &cloud->format)) {
    *error = path + ": unknown point-cloud format (expected .bin, .csv or .pcd)";
    return false;
  }
  std::string bytes;
  if (!read_file(path, &bytes, error)) {
    return false;
  }
  switch (cloud->format) {
    case CloudFormat::kitti_bin: return parse_kitti(path, bytes, cloud, error);
    case CloudFormat::csv: return parse_csv(path, bytes, cloud, error);
    case CloudFormat::pcd: return parse_pcd(path, bytes, cloud, error);
  }
  return false;
}

bool list_cloud_files(const std::vector<std::string>& inputs, std::vector<std::string>* files,
                      std::string* error) {
  files->clear();
  for (const std::string& input : inputs) {
    std::error_code ec;
    const auto status = std::filesystem::status(input, ec);
    if (ec || !std::filesystem::exists(status)) {
      *error = input + ": " + (ec ? ec.message() : std::strerror(ENOENT));
      return false;
    }
    if (!std::filesystem::is_directory(status)) {
      files->push_back(input);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& entry : std::filesystem::directory_iterator(input, ec)) {
      CloudFormat format{};
      if (entry.is_regular_file() && cloud_format_from_path(entry.path().string(), &format)) {
        found.push_back(entry.path().string());
      }
    }
    if (ec) {
      *error = input + ": " + ec.message();
      return false;
    }
    if (found.empty()) {
      *error = input + ": the directory holds no .bin, .csv or .pcd file";
      return false;
    }
    std::sort(found.begin(), found.end());
    files->insert(files->end(), found.begin(), found.end());
  }
  return true;
}

}  // namespace lidarwx::sim
