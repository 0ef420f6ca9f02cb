#pragma once
// The pure parts of digitus-commission (docs/commissioning.md): the excitation of one finger
// (paper section 4.1.1: PRBS at +-20 % duty, kept inside the joint range by flipping its sign
// near the guards, as sim::identify_finger does offline), the t,u,y log it records, the
// identification of the logs (ident::identify_all, the one code path of digitus-ident and
// digitus-sim) and the REPORT JSON. No bus, no clock: unit-tested on their own.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "digitus/ident/dataset.hpp"
#include "digitus/ident/excitation.hpp"
#include "digitus/ident/identify.hpp"

namespace digitus::commission {

/// The experiment of every finger and posture (defaults: the offline protocol of
/// sim::IdentifyExperiment, so that a commissioned model can be compared with digitus-sim's).
struct ExperimentOptions {
  double ts = 0.01;            ///< s, the stack's sample time
  double amplitude_pct = 20;   ///< PRBS levels +-amplitude (paper: +-20 % duty)
  int clock_period = 3;        ///< samples per PRBS bit (30 ms at 10 ms)
  int register_length = 10;    ///< LFSR length (period 2^n - 1 bits)
  std::uint32_t seed = 0x2A5;  ///< LFSR start state
  int samples = 3000;          ///< per posture
  /// The finger is type 1: an open-loop PRBS wanders. Outside [guard_low, guard_high] an
  /// excitation that pushes further out has its sign flipped (the applied input stays binary).
  double guard_low_deg = 20, guard_high_deg = 90;
  /// Postures in order; the first is identified on, the second validated on. With one posture
  /// the log is split at `split` (identification first).
  std::vector<std::string> postures = {"palm_perpendicular", "palm_up", "palm_down"};
  double split = 2.0 / 3.0;
  double lowpass_hz = 10;  ///< zero-phase low-pass before estimation (docs/identification.md)
  /// ConfigError naming the option and the allowed range.
  void validate() const;
  /// The excitation every posture uses (ident::prbs).
  [[nodiscard]] std::vector<double> excitation() const;
};

/// "index,middle" | "all" -> finger ids (digitus/common/fingers.hpp), distinct, in the given
/// order. ConfigError naming the bad name and the allowed ones.
std::vector<std::size_t> parse_fingers(const std::string& list);
/// "a,b,c" -> posture names (plant_sim::parse_posture checks each); ConfigError otherwise.
std::vector<std::string> parse_postures(const std::string& list);

/// One finger in one posture: the duty for each tick from the excitation and the measured
/// position, and the t,u,y log. Never throws, never allocates after construction.
class FingerExperiment {
 public:
  FingerExperiment(const std::vector<double>& excitation, const ExperimentOptions& opt);
  /// Tick index i (0-based within the experiment), position y(i): the duty to apply over
  /// [i, i+1). Records y(i) and the duty. After `samples` ticks, returns 0 (done()).
  [[nodiscard]] double on_state(double y_deg) noexcept;
  /// The plant reports what it really held over [i-1, i) (the gateway's clamp, rate limit,
  /// joint guard): the log keeps that instead of what was asked. NaN: not reported.
  void set_applied(double applied_pct) noexcept;
  /// A tick was not seen (wall mode): the row repeats the duty, its y is interpolated
  /// from the neighbours when the next state arrives (counted in gaps()).
  void on_missed_tick() noexcept;
  [[nodiscard]] bool done() const noexcept { return n_ >= samples_; }
  [[nodiscard]] int recorded() const noexcept { return n_; }
  [[nodiscard]] int gaps() const noexcept { return gaps_; }
  /// The log as an identification data set (t0 = 0, the experiment's ts).
  [[nodiscard]] ident::Dataset dataset(const std::string& name) const;

 private:
  std::vector<double> excitation_, u_, y_;
  std::vector<char> missing_;
  double ts_, lo_, hi_;
  int samples_, n_ = 0, gaps_ = 0;
};

/// The identification of one finger: identify on logs[postures[0]], validate on
/// logs[postures[1]] (one posture: split). Integrating, the paper's structure; select by the
/// validation position fit (ident::Options::select "best").
ident::Report identify_logs(const std::map<std::string, ident::Dataset>& logs,
                            const ExperimentOptions& opt, ident::Options io = {});

/// One finger's entry of REPORT: {"models": [{method, fit_id, fit_val, fit_val_position,
/// poles}], "selected", "model_file"} (plus "table", "postures").
nlohmann::json finger_report(const ident::Report& r, const std::string& model_file);

}  // namespace digitus::commission
