#pragma once
/// @file
/// Optimal linear assignment (Hungarian method in its shortest-augmenting-path form with
/// dual potentials, as in Jonker & Volgenant 1987), O(rows^2 * cols).

#include <optional>
#include <vector>

#include <Eigen/Core>

namespace nextview::estimation {

/// Assigns every row to a distinct column at minimum total cost (rows <= cols).
/// cost(i, j) = +infinity forbids the pair.
/// @returns the column of each row, or std::nullopt when every complete assignment uses a
///   forbidden pair.
/// @throws InvalidInput (kInvalidArgument) when rows > cols, (kNonFinite) for NaN or -inf.
std::optional<std::vector<int>> SolveAssignment(const Eigen::MatrixXd& cost);

}  // namespace nextview::estimation
