// Internal: applies SPOT_TARGET from the environment before the first
// dynamically dispatched call. Every public wrapper of a Highway kernel calls
// spot::detail::apply_target_from_env() first (cheap after the first call).
#pragma once

namespace spot::detail {
void apply_target_from_env();
}  // namespace spot::detail
