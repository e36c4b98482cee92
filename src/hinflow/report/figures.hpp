#pragma once
// hinflow::report — what each figure of a results folder shows: the captions of index.html.
//
// Purpose
//   The plotting scripts (plots/*.py) write fixed file names; figure_caption() says, for each
//   name, what is plotted and what to look for, around a context sentence that the report
//   builds from the stored data (the configuration the figure was drawn from). figure_rank()
//   orders a folder's figures as the paper numbers them.
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(1), 2004, Figs. 3-17.
#include <string>

namespace hinflow::report {

/// Caption (inline text) of the figure file_name (fig3_magnitude_map.png, sensors.png, ...):
/// what it plots, then context (one or more sentences, may be empty), then what to look for.
/// A name the report does not know gets a caption that says so.
std::string figure_caption(const std::string& file_name, const std::string& context);

/// Position of a known figure in the page's order; every unknown name after all known ones.
int figure_rank(const std::string& file_name);

}  // namespace hinflow::report
