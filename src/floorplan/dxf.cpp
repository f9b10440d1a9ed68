// The floor plan as DXF R2000 through dxflib: one layer per kind of line, metres ($INSUNITS 6).
// Dimensions are drawn as lines and text on their layer rather than DIMENSION entities, whose
// look every reader computes differently.
#include <dxflib/dl_dxf.h>

#include <cmath>
#include <memory>

#include "metricsfm/error.hpp"
#include "drawing.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

constexpr int kMetres = 6;  // $INSUNITS

void WriteTables(DL_Dxf& dxf, DL_WriterA& dw) {
  dw.sectionTables();
  dxf.writeVPort(dw);
  dw.tableLinetypes(4);
  dxf.writeLinetype(dw, DL_LinetypeData("BYBLOCK", "", 0, 0, 0.0));
  dxf.writeLinetype(dw, DL_LinetypeData("BYLAYER", "", 0, 0, 0.0));
  dxf.writeLinetype(dw, DL_LinetypeData("CONTINUOUS", "Solid line", 0, 0, 0.0));
  double dashed[] = {0.3, -0.15};
  dxf.writeLinetype(dw, DL_LinetypeData("DASHED", "Dashed __ __ __", 0, 2, 0.45, dashed));
  dw.tableEnd();
  struct Layer {
    PlanLayer layer;
    int colour;
    const char* linetype;
  };
  const Layer layers[] = {{PlanLayer::kWallSeen, 7, "CONTINUOUS"},  {PlanLayer::kWallExtrapolated, 8, "DASHED"},
                          {PlanLayer::kOpenSide, 1, "DASHED"},      {PlanLayer::kDimension, 5, "CONTINUOUS"},
                          {PlanLayer::kText, 7, "CONTINUOUS"},      {PlanLayer::kDoorOpening, 3, "CONTINUOUS"},
                          {PlanLayer::kDoor, 3, "CONTINUOUS"}};
  dw.tableLayers(8);
  dxf.writeLayer(dw, DL_LayerData("0", 0), DL_Attributes("", 7, 0, "CONTINUOUS", 1.0));
  for (const auto& l : layers)
    dxf.writeLayer(dw, DL_LayerData(PlanLayerName(l.layer), 0), DL_Attributes("", l.colour, 0, l.linetype, 1.0));
  dw.tableEnd();
  dw.tableStyle(1);
  dxf.writeStyle(dw, DL_StyleData("standard", 0, 0.0, 1.0, 0.0, 0, 0.12, "txt", ""));
  dw.tableEnd();
  dxf.writeView(dw);
  dxf.writeUcs(dw);
  dw.tableAppid(1);
  dxf.writeAppid(dw, "ACAD");
  dw.tableEnd();
  dxf.writeDimStyle(dw, 0.1, 0.05, 0.05, 0.05, 0.12);
  dxf.writeBlockRecord(dw);
  dw.tableEnd();
  dw.sectionEnd();
  dw.sectionBlocks();
  for (const char* block : {"*Model_Space", "*Paper_Space", "*Paper_Space0"}) {
    dxf.writeBlock(dw, DL_BlockData(block, 0, 0.0, 0.0, 0.0));
    dxf.writeEndBlock(dw, block);
  }
  dw.sectionEnd();
}

void Line(DL_Dxf& dxf, DL_WriterA& dw, const Eigen::Vector2d& a, const Eigen::Vector2d& b, PlanLayer layer) {
  dxf.writeLine(dw, DL_LineData(a.x(), a.y(), 0, b.x(), b.y(), 0), DL_Attributes(PlanLayerName(layer), 256, -1, "BYLAYER", 1.0));
}

void Text(DL_Dxf& dxf, DL_WriterA& dw, const Eigen::Vector2d& at, double height, double angle_deg, std::string text,
          PlanLayer layer) {
  for (std::size_t p; (p = text.find("+-")) != std::string::npos;) text.replace(p, 2, "%%p");  // DXF's plus-minus sign
  // Centred on `at` (horizontal 1 = centre, vertical 2 = middle); dxflib takes the angle in radians.
  dxf.writeText(dw, DL_TextData(at.x(), at.y(), 0, at.x(), at.y(), 0, height, 1.0, 0, 1, 2, text, "standard", angle_deg * M_PI / 180),
                DL_Attributes(PlanLayerName(layer), 256, -1, "BYLAYER", 1.0));
}

void WriteEntities(DL_Dxf& dxf, DL_WriterA& dw, const FloorPlan& plan) {
  dw.sectionEntities();
  for (const auto& l : plan.lines) Line(dxf, dw, l.a, l.b, l.layer);
  for (const auto& d : plan.dimensions) {
    const floorplan::DimensionDrawing dd = floorplan::DrawDimension(d);
    for (const auto& [a, b] : dd.lines) Line(dxf, dw, a, b, PlanLayer::kDimension);
    Text(dxf, dw, dd.label_at, dd.kLabelHeight, dd.label_angle_deg, d.label, PlanLayer::kDimension);
  }
  for (const auto& t : plan.texts) Text(dxf, dw, t.at, t.height, t.angle_deg, t.text, PlanLayer::kText);
  dw.sectionEnd();
}

}  // namespace

void WriteFloorPlanDxf(const FloorPlan& plan, const fs::path& file) {
  const fs::path tmp = file.string() + ".tmp";
  {
    DL_Dxf dxf;
    std::unique_ptr<DL_WriterA> dw(dxf.out(tmp.c_str(), DL_Codes::AC1015));
    if (!dw) ThrowBadInput(tmp.string(), "", "cannot be written");
    dxf.writeHeader(*dw);
    dw->dxfString(9, "$INSUNITS");
    dw->dxfInt(70, kMetres);
    dw->dxfString(9, "$MEASUREMENT");  // metric drawing
    dw->dxfInt(70, 1);
    dw->sectionEnd();
    WriteTables(dxf, *dw);
    WriteEntities(dxf, *dw, plan);
    dxf.writeObjects(*dw);
    dxf.writeObjectsEnd(*dw);
    dw->dxfEOF();
    dw->close();
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) {
    fs::remove(tmp, ec);
    ThrowBadInput(file.string(), "", "cannot be written");
  }
}

}  // namespace metricsfm
