#include "tidepile/artifact/xdmf.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include "tidepile/core/error.hpp"
#include "tidepile/core/text_file.hpp"

namespace tidepile::artifact {

namespace {

std::string data_item(const std::string& file, const std::string& path, long long n, int components, DType type) {
  const bool integer = type == DType::i32 || type == DType::i64 || type == DType::u8;
  const std::string dims = components == 1 ? std::to_string(n) : fmt::format("{} {}", n, components);
  return fmt::format(R"(<DataItem Dimensions="{}" NumberType="{}" Precision="{}" Format="HDF">{}:{}</DataItem>)", dims,
                     integer ? (type == DType::u8 ? "UChar" : "Int") : "Float", element_bytes(type), file, path);
}

}  // namespace

void write_xdmf(const std::filesystem::path& xdmf_path, const std::filesystem::path& h5_path, long long particles,
                const std::vector<XdmfFrame>& frames) {
  const std::string file = h5_path.filename().string();
  std::string xml = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
  xml += "  <Grid Name=\"snapshots\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const XdmfFrame& f = frames[i];
    xml += fmt::format("   <Grid Name=\"frame{}\" GridType=\"Uniform\">\n    <Time Value=\"{}\"/>\n", i, f.time_s);
    xml += fmt::format("    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\"/>\n",
                       particles);
    xml += fmt::format("    <Geometry GeometryType=\"XYZ\">{}</Geometry>\n",
                       data_item(file, f.position_path, particles, 3, DType::f64));
    for (const auto& field : f.fields)
      xml += fmt::format("    <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">{}</Attribute>\n", field.name,
                         field.components == 3 ? "Vector" : "Scalar",
                         data_item(file, field.h5_path, particles, field.components, field.dtype));
    xml += "   </Grid>\n";
  }
  xml += "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_text_file(xdmf_path, xml);
}

}  // namespace tidepile::artifact
