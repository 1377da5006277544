// Contact batches on 4 lanes, compiled with -mavx2 (see dem/CMakeLists.txt)
// and called only where the processor has AVX2 (contact_batch_lanes()).
#define COSSERAT_BATCH_LANES 4
#include "dem/engine/contact_batch_body.h"

namespace cosserat::dem
{
void evaluate_contact_batch_lanes4(const ContactBatchConstants& c, ContactBatch& b)
{
  evaluate(c, b);
}
} // namespace cosserat::dem
