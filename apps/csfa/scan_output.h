#pragma once
// The output folder of a scan, the same for `csfa scan`, `csfa replay` and `csfa serve`: points.ply,
// path.csv, path.ply, metrics.json, run.json, and readings.csv when recorded; joints.csv and
// path_robodk.csv with a robot. metrics.json holds the ground-truth figures only when a mesh was given.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "csfa/io/ply_format.h"
#include "csfa/io/scan_files.h"
#include "csfa/scan/beside_scan.h"
#include "csfa/scan/simulated_scan.h"
#include "scan_metrics.h"

namespace csfa::cli {

// Files every scan folder holds (csfa scan, replay, serve, a sweep's case): what StagedFolder is told
// the run writes, so that such a run refuses another kind of output folder.
inline const std::vector<std::string> kScanFolderFiles{"points.ply", "path.ply", "run.json"};

// run.json's common part: command line, the options as given (all fields, by key), what they resolved
// to, the library versions and the wall times.
nlohmann::json runJson(SimulatedScanOptions options, const SimulatedScan& s, const std::string& mesh);

// Writes every data file of `s` into the folder (not run.json), the PLY files in `format`, path.csv
// unless `pathCsv` is false (written beside the scan); returns metrics.json's content.
nlohmann::json writeScanFiles(const StagedFolder& folder, const SimulatedScan& s, double step,
                              bool groundTruth, bool readings, PlyFormat format = PlyFormat::Ascii,
                              bool pathCsv = true);

// `csfa scan`'s files for a scan taken without evaluation (options.evaluate false): the data files are
// written on a second thread while `s` is evaluated against the mesh as options say (evaluateScan),
// then metrics.json; returns its content. The files are those writeScanFiles writes. `beside`, when
// given, is finished: it wrote path.csv and (when evaluating) the accuracy beside the scan.
nlohmann::json evaluateWhileWriting(const StagedFolder& folder, const TriangleMesh& mesh,
                                    const SimulatedScanOptions& options, SimulatedScan& s, PlyFormat format,
                                    BesideScan* beside = nullptr);

// Streams the scan's probe records into `folder` beyond files.streamAbove of them (0: all in memory).
void streamInto(SimulatedScanOptions& options, const StagedFolder& folder, const ScanFileOptions& files);

// The one-line summary on stderr.
void reportScan(const SimulatedScan& s, bool groundTruth);

}  // namespace csfa::cli
