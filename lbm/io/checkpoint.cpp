#include "lbm/io/checkpoint.hpp"

#include <H5Cpp.h>

#include <cstdio>
#include <filesystem>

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

template <class T>
void write_array(H5::Group& g, const std::string& name, const T* data, std::size_t count, const H5::PredType& type) {
  const hsize_t n = count;
  H5::DataSpace space(1, &n);
  H5::DSetCreatPropList props;
  if (n > 4096) {
    const hsize_t chunk = std::min<hsize_t>(n, 1 << 18);
    props.setChunk(1, &chunk);
    props.setDeflate(1);
  }
  H5::DataSet d = g.createDataSet(name, type, space, props);
  if (n) d.write(data, type);
}

template <class T>
void read_group(const H5::H5File& f, const char* group, const H5::PredType& type,
                std::map<std::string, std::vector<T>>& out) {
  if (!f.nameExists(group)) return;
  H5::Group g = f.openGroup(group);
  for (hsize_t k = 0; k < g.getNumObjs(); ++k) {
    const std::string name = g.getObjnameByIdx(k);
    H5::DataSet d = g.openDataSet(name);
    H5::DataSpace s = d.getSpace();
    hsize_t n = 0;
    if (s.getSimpleExtentNdims() != 1) throw Error("checkpoint: dataset " + name + " is not one-dimensional");
    s.getSimpleExtentDims(&n);
    std::vector<T> v(n);
    if (n) d.read(v.data(), type);
    out[name] = std::move(v);
  }
}

}  // namespace

const std::vector<double>& Checkpoint::doubles(const std::string& n) const { return find(f64, n, "array", source); }
const std::vector<float>& Checkpoint::floats(const std::string& n) const { return find(f32, n, "array", source); }
const std::vector<std::uint8_t>& Checkpoint::bytes(const std::string& n) const { return find(u8, n, "array", source); }
double Checkpoint::number(const std::string& n) const { return find(numbers, n, "value", source); }
const std::string& Checkpoint::text(const std::string& n) const { return find(strings, n, "value", source); }

void write_checkpoint(const std::string& path, const Checkpoint& c) {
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
    for (const auto& [k, v] : c.strings) put_string(k, v);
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
        if (v.f64) write_array(g64, v.name, v.f64, v.n, H5::PredType::NATIVE_DOUBLE);
        if (v.f32) write_array(g32, v.name, v.f32, v.n, H5::PredType::NATIVE_FLOAT);
        if (v.u8) write_array(g8, v.name, v.u8, v.n, H5::PredType::NATIVE_UINT8);
      }
    }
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
  write_file_atomic(path, std::string_view(image.data(), image.size()));
}

Checkpoint read_checkpoint(const std::string& path) {
  Checkpoint c;
  c.source = path;
  try {
    H5::Exception::dontPrint();
    if (!H5::H5File::isHdf5(path)) throw Error("checkpoint " + path + ": not an HDF5 file");
    H5::H5File f(path, H5F_ACC_RDONLY);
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
    if (c.strings["magic"] != kMagic) throw Error("checkpoint " + path + ": not an lbm_drum checkpoint");
    read_group(f, "f64", H5::PredType::NATIVE_DOUBLE, c.f64);
    read_group(f, "f32", H5::PredType::NATIVE_FLOAT, c.f32);
    read_group(f, "u8", H5::PredType::NATIVE_UINT8, c.u8);
  } catch (const H5::Exception& e) {
    throw Error("cannot read the checkpoint " + path + ": " + e.getDetailMsg());
  }
  return c;
}

}  // namespace lbm::io
