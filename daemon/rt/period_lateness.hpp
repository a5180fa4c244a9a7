#pragma once
// How a control period's work ended against its deadlines, the one rule for both clocks: the
// real one of RtLoop::run (clock_nanosleep) and the simulated one of a supervised scenario
// (where an overrun fault adds work time). A period whose work runs past the next deadline is
// late; the deadlines its work ran a whole period past are skipped, not run as a burst of late
// periods (each of which would act on an old sample), and the command holds over them.
namespace ambd::daemon {

struct PeriodLateness {
  double late_s = 0.0;  ///< the work's end past the next deadline [s]; <= 0: on time
  /// Deadlines, from the next one on, that get no period: the next period runs at deadline
  /// skipped + 1 after this one's (late by less than a period: the next, at once).
  long skipped = 0;
};

/// work_s: from this period's deadline to the end of its work [s]; period_s > 0.
[[nodiscard]] constexpr PeriodLateness lateness_of(double work_s, double period_s) noexcept {
  PeriodLateness l;
  l.late_s = work_s - period_s;
  if (l.late_s > 0.0) l.skipped = static_cast<long>(l.late_s / period_s);
  return l;
}

}  // namespace ambd::daemon
