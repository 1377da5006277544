// Contact batches on 2 lanes (SSE2: every x86-64 processor; elsewhere the
// compiler's generic vectors).
#define COSSERAT_BATCH_LANES 2
#include "dem/engine/contact_batch_body.h"

namespace cosserat::dem
{
void evaluate_contact_batch_lanes2(const ContactBatchConstants& c, ContactBatch& b)
{
  evaluate(c, b);
}

namespace
{
bool processor_has_avx2()
{
#if defined(COSSERAT_DEM_HAVE_LANES4)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}
} // namespace

int contact_batch_lanes()
{
  static const int lanes = processor_has_avx2() ? 4 : 2;
  return lanes;
}

void evaluate_contact_batch(const ContactBatchConstants& c, ContactBatch& b)
{
#if defined(COSSERAT_DEM_HAVE_LANES4)
  if (contact_batch_lanes() == 4)
  {
    evaluate_contact_batch_lanes4(c, b);
    return;
  }
#endif
  evaluate(c, b);
}
} // namespace cosserat::dem
