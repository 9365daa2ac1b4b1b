// libFuzzer target for the LoLA sensor decoder: whatever bytes arrive on the socket, decode()
// must return a result (never throw, crash, read out of bounds or allocate without bound), and
// the result must be consistent.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "hal_nao/lola_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  using namespace naostack::lola;
  static SensorDecoder decoder_a(BatteryOrder::ChargeStatusCurrentTemp);
  static SensorDecoder decoder_b(BatteryOrder::ChargeCurrentStatusTemp);
  SensorFrame f;
  const DecodeResult r = decoder_a.decode(data, size, f);
  if (r.error != DecodeError::Incomplete && r.ok() && (r.consumed == 0 || r.consumed > size)) std::abort();
  if (r.ok()) {
    // The same bytes decode the same way with the other battery order, apart from the battery.
    SensorFrame g;
    const DecodeResult r2 = decoder_b.decode(data, size, g);
    if (!r2.ok() || r2.consumed != r.consumed) std::abort();
    if (g.position_rad != f.position_rad || g.battery_charge != f.battery_charge) {
      // NaN compares unequal to itself: only flag real differences.
      for (size_t i = 0; i < f.position_rad.size(); ++i) {
        if (f.position_rad[i] == f.position_rad[i] && f.position_rad[i] != g.position_rad[i]) std::abort();
      }
    }
    if (f.body_id.size > ShortString::kCapacity) std::abort();
  }
  char msg[160];
  describe(r, msg, sizeof(msg));
  return 0;
}
