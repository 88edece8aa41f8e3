#include "lbm/io/checkpoint.hpp"

#include <H5Cpp.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <sstream>

#include "lbm/core/error.hpp"
#include "lbm/io/atomic_file.hpp"

namespace lbm::io {

namespace {

constexpr const char* kMagic = "lbm_drum checkpoint";

template <class V>
const typename V::mapped_type& find(const V& map, const std::string& name, const std::string& what,
                                    const std::string& source) {
  const auto it = map.find(name);
  if (it == map.end()) throw Error("checkpoint " + source + ": no " + what + " '" + name + "'");
  return it->second;
}

/// Writes `count` values from `data`: contiguous, or (run > 0) runs of `run` values one every
/// `stride` values (Checkpoint::View).
template <class T>
void write_array(H5::Group& g, const std::string& name, const T* data, std::size_t count, const H5::PredType& type,
                 std::size_t run = 0, std::size_t stride = 0) {
  const hsize_t n = count;
  H5::DataSpace space(1, &n);
  H5::DSetCreatPropList props;
  if (n > 4096) {
    const hsize_t chunk = std::min<hsize_t>(n, 1 << 18);
    props.setChunk(1, &chunk);
    props.setDeflate(1);
  }
  H5::DataSet d = g.createDataSet(name, type, space, props);
  if (!n) return;
  if (!run || run == count) {
    d.write(data, type);
    return;
  }
  if (count % run || stride < run) throw Error("checkpoint: the view " + name + " is not whole runs");
  const hsize_t runs = count / run, start = 0, step = stride, block = run, extent = (runs - 1) * stride + run;
  H5::DataSpace memory(1, &extent);
  memory.selectHyperslab(H5S_SELECT_SET, &runs, &start, &step, &block);
  d.write(data, type, memory, space);
}

/// The runs of an axis of a box, `n` cells from `lo`, wrapped into [0, size): per run its first
/// cell in the grid and in the box, and its cells.
struct AxisRun {
  int global, local, count;
};
std::vector<AxisRun> runs(int lo, int n, int size) {
  std::vector<AxisRun> r;
  for (int l = 0; l < n; ++l) {
    const int g = ((lo + l) % size + size) % size;
    if (!r.empty() && r.back().global + r.back().count == g)
      ++r.back().count;
    else
      r.push_back({g, l, 1});
  }
  return r;
}

/// The cells of `box` of dataset `d` (of the `dims` grid's cells): for each run of z and of y a
/// regular hyperslab of whole x rows, read into its place in the box.
template <class T>
std::vector<T> read_box(const H5::DataSet& d, const H5::PredType& type, const BoxRead& b) {
  const auto& box = b.box;
  if (box.lo[0] != 0 || box.n[0] != b.dims[0]) throw Error("checkpoint: a box read needs whole x rows");
  const hsize_t nx = hsize_t(b.dims[0]), ny = hsize_t(b.dims[1]), bny = hsize_t(box.n[1]);
  std::vector<T> v(std::size_t(nx * bny * hsize_t(box.n[2])));
  if (v.empty()) return v;
  H5::DataSpace file = d.getSpace();
  const hsize_t local = v.size();
  H5::DataSpace memory(1, &local);
  for (const AxisRun& z : runs(box.lo[2], box.n[2], b.dims[2]))
    for (const AxisRun& y : runs(box.lo[1], box.n[1], b.dims[1])) {
      const hsize_t count = hsize_t(z.count), block = nx * hsize_t(y.count);
      const hsize_t fstart = nx * (hsize_t(y.global) + ny * hsize_t(z.global)), fstride = nx * ny;
      const hsize_t mstart = nx * (hsize_t(y.local) + bny * hsize_t(z.local)), mstride = nx * bny;
      file.selectHyperslab(H5S_SELECT_SET, &count, &fstart, &fstride, &block);
      memory.selectHyperslab(H5S_SELECT_SET, &count, &mstart, &mstride, &block);
      d.read(v.data(), type, memory, file);
    }
  return v;
}

template <class T>
void read_group(const H5::H5File& f, const char* group, const H5::PredType& type,
                std::map<std::string, std::vector<T>>& out, const BoxRead* box) {
  if (!f.nameExists(group)) return;
  H5::Group g = f.openGroup(group);
  const hsize_t cells = box ? hsize_t(box->dims[0]) * hsize_t(box->dims[1]) * hsize_t(box->dims[2]) : 0;
  for (hsize_t k = 0; k < g.getNumObjs(); ++k) {
    const std::string name = g.getObjnameByIdx(k);
    H5::DataSet d = g.openDataSet(name);
    H5::DataSpace s = d.getSpace();
    hsize_t n = 0;
    if (s.getSimpleExtentNdims() != 1) throw Error("checkpoint: dataset " + name + " is not one-dimensional");
    s.getSimpleExtentDims(&n);
    if (box && n == cells) {
      out[name] = read_box<T>(d, type, *box);
      continue;
    }
    std::vector<T> v(n);
    if (n) d.read(v.data(), type);
    out[name] = std::move(v);
  }
}

/// The attributes of `f`: strings, and every other attribute as a number.
void read_attributes(const H5::H5File& f, Checkpoint& c) {
  for (int k = 0; k < f.getNumAttrs(); ++k) {
    H5::Attribute a = f.openAttribute(static_cast<unsigned>(k));
    const std::string name = a.getName();
    if (a.getTypeClass() == H5T_STRING) {
      std::string v;
      a.read(a.getStrType(), v);
      c.strings[name] = v;
    } else {
      double v = 0;
      a.read(H5::PredType::NATIVE_DOUBLE, &v);
      c.numbers[name] = v;
    }
  }
}

/// For a manifest (a checkpoint with "pieces"): every piece is there, an lbm_drum checkpoint,
/// and of this manifest's checkpoint (its stamp). HDF5 reads a missing piece as zeros.
void check_pieces(const std::string& path, const Checkpoint& c) {
  const auto it = c.strings.find("pieces");
  if (it == c.strings.end()) return;
  const auto stamp = c.strings.find("stamp");
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::istringstream files(it->second);
  std::string file;
  while (std::getline(files, file)) {
    const std::string piece = (dir / file).string();
    const std::string where = "checkpoint " + path + ": its piece " + piece;
    const std::string keep =
        " (a checkpoint written on ranks is the file and the directory of its pieces beside it: "
        "keep or copy both)";
    if (!std::filesystem::exists(piece)) throw Error(where + " is missing" + keep);
    if (!H5::H5File::isHdf5(piece)) throw Error(where + " is not an HDF5 file" + keep);
    H5::H5File f(piece, H5F_ACC_RDONLY);
    Checkpoint p;
    read_attributes(f, p);
    if (p.strings["magic"] != kMagic) throw Error(where + " is not an lbm_drum checkpoint" + keep);
    if (stamp == c.strings.end() || p.strings["stamp"] != stamp->second)
      throw Error(where + " belongs to another checkpoint (stamp '" + p.strings["stamp"] + "', the manifest's '" +
                  (stamp == c.strings.end() ? std::string() : stamp->second) + "')" + keep);
  }
}

}  // namespace

const std::vector<double>& Checkpoint::doubles(const std::string& n) const { return find(f64, n, "array", source); }
const std::vector<float>& Checkpoint::floats(const std::string& n) const { return find(f32, n, "array", source); }
const std::vector<std::uint8_t>& Checkpoint::bytes(const std::string& n) const { return find(u8, n, "array", source); }
double Checkpoint::number(const std::string& n) const { return find(numbers, n, "value", source); }
const std::string& Checkpoint::text(const std::string& n) const { return find(strings, n, "value", source); }

namespace {

/// The file image of `c` (and of what `more` adds to the file), built in memory.
std::vector<char> file_image(const std::string& path, const Checkpoint& c,
                             const std::function<void(H5::H5File&)>& more) {
  // The file is built in memory (HDF5's core driver, no backing store) and its image written by
  // write_file_atomic: HDF5 never meets a full disk (a failed flush there left a half-closed file
  // that crashed the library at exit), and a failure names the file and the reason.
  std::vector<char> image;
  try {
    H5::Exception::dontPrint();
    H5::FileAccPropList memory;
    memory.setCore(1 << 22, false);
    H5::H5File f(path, H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, memory);
    H5::StrType str(H5::PredType::C_S1, H5T_VARIABLE);
    H5::DataSpace scalar(H5S_SCALAR);
    auto put_string = [&](const std::string& name, const std::string& value) {
      H5::Attribute a = f.createAttribute(name, str, scalar);
      a.write(str, value);
    };
    put_string("magic", kMagic);
    for (const auto& [k, v] : c.strings)
      if (k != "magic") put_string(k, v);  // a checkpoint read back holds it too
    for (const auto& [k, v] : c.numbers) {
      H5::Attribute a = f.createAttribute(k, H5::PredType::NATIVE_DOUBLE, scalar);
      a.write(H5::PredType::NATIVE_DOUBLE, &v);
    }
    {
      H5::Group g64 = f.createGroup("f64"), g32 = f.createGroup("f32"), g8 = f.createGroup("u8");
      for (const auto& [k, v] : c.f64) write_array(g64, k, v.data(), v.size(), H5::PredType::NATIVE_DOUBLE);
      for (const auto& [k, v] : c.f32) write_array(g32, k, v.data(), v.size(), H5::PredType::NATIVE_FLOAT);
      for (const auto& [k, v] : c.u8) write_array(g8, k, v.data(), v.size(), H5::PredType::NATIVE_UINT8);
      for (const Checkpoint::View& v : c.views) {
        if (v.f64) write_array(g64, v.name, v.f64, v.n, H5::PredType::NATIVE_DOUBLE, v.run, v.stride);
        if (v.f32) write_array(g32, v.name, v.f32, v.n, H5::PredType::NATIVE_FLOAT, v.run, v.stride);
        if (v.u8) write_array(g8, v.name, v.u8, v.n, H5::PredType::NATIVE_UINT8, v.run, v.stride);
      }
    }
    if (more) more(f);
    f.flush(H5F_SCOPE_GLOBAL);
    const ssize_t size = H5Fget_file_image(f.getId(), nullptr, 0);
    if (size <= 0) throw Error("cannot build the checkpoint " + path + " in memory");
    image.resize(std::size_t(size));
    if (H5Fget_file_image(f.getId(), image.data(), image.size()) != size)
      throw Error("cannot build the checkpoint " + path + " in memory");
    f.close();
  } catch (const H5::Exception& e) {
    throw Error("cannot build the checkpoint " + path + " in memory: " + e.getDetailMsg());
  }
  return image;
}

const char* group_of(ArrayType t) { return t == ArrayType::kF64 ? "f64" : t == ArrayType::kF32 ? "f32" : "u8"; }
hid_t native_type(ArrayType t) {
  return t == ArrayType::kF64 ? H5T_NATIVE_DOUBLE : t == ArrayType::kF32 ? H5T_NATIVE_FLOAT : H5T_NATIVE_UINT8;
}

/// A dataset of all `total` cells whose blocks are the pieces' datasets `group`/`name`: piece
/// box (lo, n), x whole, is the regular 1-D hyperslab of n_z runs of nx n_y cells, one every
/// nx ny cells from nx (lo_y + ny lo_z).
void create_virtual(H5::H5File& f, const CellArrayName& a, std::array<int, 3> dims, const std::vector<Piece>& pieces) {
  const hsize_t nx = hsize_t(dims[0]), ny = hsize_t(dims[1]), total = nx * ny * hsize_t(dims[2]);
  const hid_t space = H5Screate_simple(1, &total, nullptr), dcpl = H5Pcreate(H5P_DATASET_CREATE);
  const std::string source = std::string("/") + group_of(a.type) + "/" + a.name;
  bool ok = space >= 0 && dcpl >= 0;
  for (const Piece& p : pieces) {
    const hsize_t n = hsize_t(p.box.n[0]) * hsize_t(p.box.n[1]) * hsize_t(p.box.n[2]);
    const hsize_t start = nx * (hsize_t(p.box.lo[1]) + ny * hsize_t(p.box.lo[2])), stride = nx * ny,
                  count = hsize_t(p.box.n[2]), block = nx * hsize_t(p.box.n[1]);
    const hid_t src = H5Screate_simple(1, &n, nullptr);
    ok = ok && src >= 0 && H5Sselect_hyperslab(space, H5S_SELECT_SET, &start, &stride, &count, &block) >= 0 &&
         H5Pset_virtual(dcpl, space, p.file.c_str(), source.c_str(), src) >= 0;
    if (src >= 0) H5Sclose(src);
  }
  const hid_t whole = H5Screate_simple(1, &total, nullptr);
  const hid_t g = H5Gopen2(f.getId(), group_of(a.type), H5P_DEFAULT);
  const hid_t d = ok && whole >= 0 && g >= 0
                      ? H5Dcreate2(g, a.name.c_str(), native_type(a.type), whole, H5P_DEFAULT, dcpl, H5P_DEFAULT)
                      : -1;
  if (d >= 0) H5Dclose(d);
  if (g >= 0) H5Gclose(g);
  if (whole >= 0) H5Sclose(whole);
  if (space >= 0) H5Sclose(space);
  if (dcpl >= 0) H5Pclose(dcpl);
  if (d < 0) throw Error("cannot create the virtual dataset " + source + " over the pieces");
}

}  // namespace

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  const std::vector<char> image = file_image(path, c, {});
  write_file_atomic(path, std::string_view(image.data(), image.size()));
}

std::filesystem::path pieces_directory(const std::filesystem::path& manifest) {
  std::filesystem::path p = manifest;
  return p.replace_extension(".ranks");
}

std::string piece_file(const std::filesystem::path& manifest, int r) {
  char name[32];
  std::snprintf(name, sizeof name, "rank_%04d.h5", r);
  return (pieces_directory(manifest.filename()) / name).string();
}

void write_manifest(const std::string& path, const Checkpoint& c, std::array<int, 3> dims,
                    const std::vector<Piece>& pieces, const std::vector<CellArrayName>& cell_arrays) {
  if (!c.strings.count("stamp")) throw Error("checkpoint manifest " + path + ": no stamp");
  // The pieces must tile the box: x whole, inside it, their cells the box's (they are the
  // decomposition's owned blocks, which do not overlap).
  std::size_t cells = 0;
  std::string files;
  for (const Piece& p : pieces) {
    const auto &lo = p.box.lo, &n = p.box.n;
    if (lo[0] != 0 || n[0] != dims[0] || lo[1] < 0 || lo[2] < 0 || lo[1] + n[1] > dims[1] || lo[2] + n[2] > dims[2])
      throw Error("checkpoint manifest " + path + ": the piece " + p.file + " is not a block of the box");
    cells += std::size_t(n[0]) * std::size_t(n[1]) * std::size_t(n[2]);
    files += p.file + "\n";
  }
  if (cells != std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]))
    throw Error("checkpoint manifest " + path + ": the pieces do not tile the box");
  Checkpoint m = c;
  m.strings["pieces"] = files;
  const std::vector<char> image = file_image(path, m, [&](H5::H5File& f) {
    for (const CellArrayName& a : cell_arrays) create_virtual(f, a, dims, pieces);
  });
  write_file_atomic(path, std::string_view(image.data(), image.size()));
}

Checkpoint read_checkpoint(const std::string& path, const BoxRead* box) {
  Checkpoint c;
  c.source = path;
  try {
    H5::Exception::dontPrint();
    if (!H5::H5File::isHdf5(path)) throw Error("checkpoint " + path + ": not an HDF5 file");
    H5::H5File f(path, H5F_ACC_RDONLY);
    read_attributes(f, c);
    if (c.strings["magic"] != kMagic) throw Error("checkpoint " + path + ": not an lbm_drum checkpoint");
    check_pieces(path, c);
    read_group(f, "f64", H5::PredType::NATIVE_DOUBLE, c.f64, box);
    read_group(f, "f32", H5::PredType::NATIVE_FLOAT, c.f32, box);
    read_group(f, "u8", H5::PredType::NATIVE_UINT8, c.u8, box);
  } catch (const H5::Exception& e) {
    throw Error("cannot read the checkpoint " + path + ": " + e.getDetailMsg());
  }
  return c;
}

}  // namespace lbm::io
