// Pictures of the evaluation (PNG via cairo): per scenario and method, the
// map with every trial's trajectory, the pedestrians' paths and where each
// was first detected; a bar chart of the three Table II metrics against the
// paper's values.
#pragma once

#include <string>
#include <vector>

#include "tools/sim/report.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/trial_log.hpp"

namespace spot::sim {

// Map picture of `logs` (all trials of one scenario and method).
void plot_trials(const Scenario& scenario, const std::vector<const TrialLog*>& logs, double d_f,
                 const std::string& title, const std::string& png_path);

// Bar chart: success %, lead time s, coverage % per method, ours (averaged
// over results.average_over) next to the paper's Table II.
void plot_table2(const Results& results, const std::string& png_path);

}  // namespace spot::sim
