// Pictures of the evaluation (PNG via cairo): per scenario and method, the
// map with every trial's trajectory, the pedestrians' paths and where each
// was first detected; a bar chart of the three Table II metrics against the
// paper's values.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "tools/sim/report.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/trial_log.hpp"

namespace spot::sim {

struct PictureSize {
  int width = 0, height = 0;  // px
};

// Map picture of `logs` (all trials of one scenario and method): the static
// obstacles, each trial's xy trajectory coloured by outcome (success green,
// collision red with an X where it ended, timeout orange), the pedestrians'
// true paths (thin blue), and for each pedestrian the place it was first
// detected with the UAV's position at that moment (dashed line between);
// start, goal, title, legend and metre ticks. Its size is
// trials_picture_size(scenario.bounds). Throws std::runtime_error naming
// png_path when it cannot be written.
void plot_trials(const Scenario& scenario, const std::vector<const TrialLog*>& logs, double d_f,
                 const std::string& title, const std::string& png_path);

// 1000 px wide; the map keeps the bounds' aspect (its height capped at 1200 px).
PictureSize trials_picture_size(const std::array<double, 4>& bounds);

// Bar chart: success %, lead time s, coverage % per method, ours (averaged
// over results.average_over) next to the paper's Table II; three panels,
// table2_picture_size(). Throws std::runtime_error naming png_path when it
// cannot be written.
void plot_table2(const Results& results, const std::string& png_path);
PictureSize table2_picture_size();

// Achieved against possible lead time per encounter (the opportunity bound)
// for one scenario: one panel per method present, a dot per encounter of its
// trials, the diagonal (achieved = possible) and each method's camera
// efficiency in its title. bound_picture_size(methods). Throws
// std::runtime_error naming png_path when it cannot be written.
void plot_bound(const Results& results, const std::string& scenario, const std::string& png_path);
PictureSize bound_picture_size(std::size_t methods);

}  // namespace spot::sim
