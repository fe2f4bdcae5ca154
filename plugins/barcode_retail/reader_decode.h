#ifndef CHECKOUT_BARCODE_RETAIL_READER_DECODE_H_
#define CHECKOUT_BARCODE_RETAIL_READER_DECODE_H_

// Internal to reader.cc: the reader's views decoded by the worker pool (and
// our DataBar Limited decoder), their reads mapped back to the frame, and the
// partial-symbol test run on them.

#include <opencv2/core.hpp>

#include <vector>

#include "acceptance.h"
#include "localise.h"
#include "reader.h"
#include "reader_views.h"
#include "worker_pool.h"

namespace checkout::barcode_retail {

/// zbar's scan lines in megapixels (lines x their length) per stage of read().
struct ZbarWork {
  double decode = 0, fallback = 0, confirm = 0, enhance = 0;
  double* now = &decode;  ///< the stage running
};

/// Decodes `views` from index `first` on with both decoders (zbar on each
/// view's `zbar_part`, scanning the rows `rows` asks for) and with our DataBar
/// Limited decoder, appending the reads to `obs` in original pixels. Contained
/// worker crashes are added to `counts`, zbar's scan lines to `*work.now`.
void decode_views(WorkerPool& pool, const std::vector<View>& views, size_t first,
                  std::vector<Observation>& obs, CrashCounts& counts, ZbarWork& work,
                  ZbarRows rows);

/// Flags the reads `obs[first..]` (made in `views` of `gray`; `found` are the
/// localiser's regions) whose bars continue past their decoded extent
/// (Observation::partial).
void mark_partial(const cv::Mat& gray, const std::vector<View>& views,
                  const std::vector<Candidate>& found, std::vector<Observation>& obs, size_t first);

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_READER_DECODE_H_
