// Internal to src/eval (scoring.cpp): the steps of EvaluateInputs that turn registered clouds into figures
// (floor, furniture heights, distance distributions), and a printf-style formatter for messages.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "metricsfm/eval.hpp"

namespace metricsfm::scoring {

// printf into a string (messages and warnings with figures).
std::string FormatFigures(const char* fmt, double a, double b = 0, double c = 0);

std::vector<Eigen::Vector3f> Transformed(const std::vector<Eigen::Vector3f>& pts, const Eigen::Matrix4d& T);

// Height along `up` of the reference's floor (NaN for an empty cloud).
double FloorLevel(const std::vector<Eigen::Vector3f>& pts, const Eigen::Vector3d& up);
// The reference floor's height above the model's z = 0 in metres, through the scale-corrected
// similarity S (so that the scale error does not show up as a floor offset); NaN when unknown.
double FloorOffset(const PointCloud& reference, double ref_floor, const Eigen::Matrix4d& S, const Eigen::Vector3d& up);

// Furniture tops: the scale stage's evidence (`transform`, `segments`: JSON text, "" = none)
// against the same surfaces in the reference, found around the mapped segment centroid. Without
// a reference (nullptr) only the model's heights.
std::vector<HeightComparison> CompareHeights(const std::string& transform, const std::string& segments,
                                             const PointCloud& model, const PointCloud* reference,
                                             const Eigen::Matrix4d& S, double ref_floor, const Eigen::Vector3d& up);

// Accuracy, completeness and F1 at each threshold.
std::vector<ThresholdScore> ThresholdScores(const std::vector<float>& d_mr, const std::vector<float>& d_rm,
                                            const std::vector<double>& thresholds_m);
// The distance histograms and cumulative curves of `plots` (its bins and steps as set).
void DistancePlots(const std::vector<float>& d_mr, const std::vector<float>& d_rm, EvalPlots& plots);
// The height histogram of the model's upward-facing points and the classes of the scale evidence.
void HeightPlot(const PointCloud& model, const std::string& transform, EvalPlots& plots);

}  // namespace metricsfm::scoring
