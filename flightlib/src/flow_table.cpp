// Explicit instantiations of the flight-table interpolator and the flow prior for the three
// flightlib scalars, so their object code exists for the no-heap check and cross builds.
#include "dosekit/flight/flow_table.hpp"
#include "dosekit/flight/flow_prior.hpp"

namespace dosekit::flight {

template class FlowTable<float>;
template class FlowTable<double>;
template class FlowTable<Fix64>;
template struct FlowTableView<float>;
template struct FlowTableView<double>;
template struct FlowTableView<Fix64>;
template class FlowPrior<float>;
template class FlowPrior<double>;
template class FlowPrior<Fix64>;

}  // namespace dosekit::flight
