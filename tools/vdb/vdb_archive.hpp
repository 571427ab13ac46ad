// The spray's .vdb files (SpraySurface::write): the bytes OpenVDB 10's
// archive writer gives (io::Archive::write, seekable, as io::File::write
// calls it), with each leaf's inactive values classified once. OpenVDB
// scans every leaf twice for that: for the grid metadata
// "file_delayed_load" (a byte per leaf saying how its inactive values are
// stored, computed in writeGrid before anything of the grid is written)
// and again when it writes the leaf; each scan steps voxel by voxel
// through the inactive values. Here one pass of word operations gives each
// leaf's byte where its inactive values are all the background or its
// negative (every leaf of the spray's grids), and the leaves' bytes go
// into a buffer of our own. Anything else (another value type, half
// floats, Blosc or Zip, a leaf with other inactive values) is written by
// OpenVDB's own code, so the bytes are the same in every case. An
// implementation header: only spray_surface.cpp includes it (and its test).
#pragma once

#include "vdb/sphere_raster.hpp"

#include <openvdb/io/Archive.h>
#include <openvdb/io/Compression.h>
#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/openvdb.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <cstdint>
#include <cstring>
#include <memory>
#include <ostream>
#include <set>
#include <vector>

namespace fountain::vdb {

// Bits of 64 values (bit k: values[k]) that equal v as OpenVDB compares
// them (math::isExactlyEqual: ==, so +0 equals -0 and NaN nothing).
inline uint64_t equal_bits(const float* values, float v) { return test_bits<FloatTest::kEqual>(values, v); }
// (each component ==, as Vec3's ==).
inline uint64_t equal_bits(const openvdb::Vec3s* values, const openvdb::Vec3s& v) {
    uint64_t bits = 0;
#if defined(__SSE2__)
    // Four voxels are three registers: x y z x, y z x y, z x y z. Of their
    // twelve compare bits, voxel j's are 3 j to 3 j + 2.
    const __m128 a = _mm_setr_ps(v[0], v[1], v[2], v[0]), b = _mm_setr_ps(v[1], v[2], v[0], v[1]),
                 c = _mm_setr_ps(v[2], v[0], v[1], v[2]);
    const float* f = values[0].asPointer();
    for (int k = 0; k < 64; k += 4, f += 12) {
        const unsigned m = unsigned(_mm_movemask_ps(_mm_cmpeq_ps(_mm_loadu_ps(f), a))) |
                           unsigned(_mm_movemask_ps(_mm_cmpeq_ps(_mm_loadu_ps(f + 4), b))) << 4 |
                           unsigned(_mm_movemask_ps(_mm_cmpeq_ps(_mm_loadu_ps(f + 8), c))) << 8;
        const unsigned all = m & (m >> 1) & (m >> 2);
        bits |= uint64_t((all & 1) | ((all >> 2) & 2) | ((all >> 4) & 4) | ((all >> 6) & 8)) << k;
    }
#else
    for (int k = 0; k < 64; ++k) {
        const openvdb::Vec3s& a = values[k];
        bits |= uint64_t((a[0] == v[0]) & (a[1] == v[1]) & (a[2] == v[2])) << k;
    }
#endif
    return bits;
}

// How a leaf's inactive values are stored (io::MaskCompress's metadata),
// when each is the background or its negative: then the byte is
// NO_MASK_OR_INACTIVE_VALS (none is -background, or the two are equal),
// NO_MASK_AND_MINUS_BG (all are) or MASK_AND_NO_INACTIVE_VALS (both occur;
// `select` gets the background's bits, as OpenVDB's selection mask).
// False for a leaf with any other inactive value.
template <typename LeafT>
bool background_code(const LeafT& leaf, const typename LeafT::ValueType& background, int8_t& code,
                     uint64_t select[LeafT::SIZE / 64]) {
    const typename LeafT::ValueType minus = openvdb::math::negative(background);
    const bool same = openvdb::math::isExactlyEqual(background, minus);
    const auto* values = leaf.buffer().data();
    uint64_t any_bg = 0, any_minus = 0;
    for (openvdb::Index w = 0; w < LeafT::SIZE / 64; ++w) {
        const uint64_t off = ~leaf.valueMask().template getWord<uint64_t>(w);
        select[w] = 0;
        if (!off) continue;
        const uint64_t bg = equal_bits(values + 64 * w, background);
        const uint64_t neg = same ? bg : equal_bits(values + 64 * w, minus);
        if (off & ~(bg | neg)) return false;
        select[w] = off & bg;
        any_bg |= select[w];
        any_minus |= off & neg & ~bg;
    }
    code = !any_minus ? int8_t(openvdb::io::NO_MASK_OR_INACTIVE_VALS)
           : !any_bg  ? int8_t(openvdb::io::NO_MASK_AND_MINUS_BG)
                      : int8_t(openvdb::io::MASK_AND_NO_INACTIVE_VALS);
    return true;
}

// io::Archive with write_to(): the grids' file as OpenVDB writes it (seekable).
class VdbArchive : public openvdb::io::Archive {
public:
    explicit VdbArchive(uint32_t compression) { setCompression(compression); }

    void write_to(std::ostream& os, const openvdb::GridPtrVec& grids) const {
        if (!fast(grids)) return openvdb::io::Archive::write(os, grids, /*seekable=*/true);
        // Archive::write's steps (grids with distinct names and trees).
        openvdb::io::StreamMetadata::Ptr stream = std::make_shared<openvdb::io::StreamMetadata>();
        openvdb::io::setStreamMetadataPtr(os, stream, /*transfer=*/false);
        openvdb::io::setDataCompression(os, compression());
        openvdb::io::setWriteGridStatsMetadata(os, isGridStatsMetadataEnabled());
        writeHeader(os, /*seekable=*/true);
        openvdb::MetaMap().writeMeta(os);
        const int32_t count = int32_t(grids.size());
        os.write(reinterpret_cast<const char*>(&count), sizeof count);
        for (const openvdb::GridBase::Ptr& grid : grids) {
            openvdb::io::GridDescriptor gd(grid->getName(), grid->type(), grid->saveFloatAsHalf());
            if (const auto f = openvdb::GridBase::grid<openvdb::FloatGrid>(grid))
                write_grid(gd, *f, os);
            else
                write_grid(gd, *openvdb::GridBase::grid<openvdb::Vec3SGrid>(grid), os);
            openvdb::io::setStreamMetadataPtr(os, stream, /*transfer=*/false);
            openvdb::io::setDataCompression(os, compression());
        }
    }

private:
    // Grids this writer takes: float and Vec3s, full floats, named, with
    // distinct names and trees, mask compression alone.
    bool fast(const openvdb::GridPtrVec& grids) const {
        // The steps below are OpenVDB 10's; another version writes its own.
        if (OPENVDB_LIBRARY_MAJOR_VERSION_NUMBER != 10) return false;
        if (compression() != openvdb::io::COMPRESS_ACTIVE_MASK) return false;
        std::set<std::string> names;
        std::set<const openvdb::TreeBase*> trees;
        for (const openvdb::GridBase::Ptr& g : grids) {
            if (!g || g->saveFloatAsHalf() || g->getName().empty() || !names.insert(g->getName()).second ||
                !trees.insert(&g->baseTree()).second)
                return false;
            if (!openvdb::GridBase::grid<openvdb::FloatGrid>(g) && !openvdb::GridBase::grid<openvdb::Vec3SGrid>(g))
                return false;
        }
        return true;
    }

    // Archive::writeGrid's steps, the leaves classified once.
    template <typename GridT>
    void write_grid(openvdb::io::GridDescriptor& gd, const GridT& grid, std::ostream& os) const {
        using LeafT = typename GridT::TreeType::LeafNodeType;
        constexpr openvdb::Index kWords = LeafT::SIZE / 64;
        openvdb::io::StreamMetadata::Ptr stream =
            std::make_shared<openvdb::io::StreamMetadata>(*openvdb::io::getStreamMetadataPtr(os));
        stream->setHalfFloat(false);
        stream->gridMetadata() = static_cast<const openvdb::MetaMap&>(grid);
        openvdb::io::setStreamMetadataPtr(os, stream, /*transfer=*/false);
        gd.writeHeader(os);
        const int64_t offsets_at = int64_t(os.tellp());
        gd.writeStreamPos(os);
        gd.setGridPos(os.tellp());
        setGridCompression(os, grid);

        // Each leaf's byte (and selection mask), in the tree's leaf order.
        const auto& tree = grid.tree();
        const auto background = tree.background();
        std::vector<const LeafT*> leaves;
        leaves.reserve(tree.leafCount());
        for (auto it = tree.cbeginLeaf(); it; ++it) leaves.push_back(it.getLeaf());
        std::vector<int8_t> codes(leaves.size());
        std::vector<uint8_t> own(leaves.size());
        std::vector<uint64_t> selects(leaves.size() * kWords);
        for (size_t l = 0; l < leaves.size(); ++l) {
            own[l] = background_code(*leaves[l], background, codes[l], &selects[l * kWords]);
            if (!own[l])
                codes[l] = openvdb::io::MaskCompress<typename LeafT::ValueType, typename LeafT::NodeMaskType>(
                               leaves[l]->valueMask(), typename LeafT::NodeMaskType(), leaves[l]->buffer().data(),
                               background)
                               .metadata;
        }
        const openvdb::GridBase::Ptr meta = openvdb::ConstPtrCast<openvdb::GridBase>(grid.copyGrid());
        meta->insertMeta(openvdb::GridBase::META_FILE_DELAYED_LOAD, openvdb::io::DelayedLoadMetadata());
        if (!leaves.empty()) {
            auto delayed = meta->template getMetadata<openvdb::io::DelayedLoadMetadata>(
                openvdb::GridBase::META_FILE_DELAYED_LOAD);
            delayed->resizeMask(leaves.size());
            for (size_t l = 0; l < leaves.size(); ++l) delayed->setMask(l, codes[l]);
        }
        if (openvdb::io::getWriteGridStatsMetadata(os)) {
            meta->addStatsMetadata();
            const std::string compressed = openvdb::io::compressionToString(openvdb::io::getDataCompression(os));
            meta->insertMeta(openvdb::GridBase::META_FILE_COMPRESSION, openvdb::StringMetadata(compressed));
        }
        meta->writeMeta(os);
        grid.writeTransform(os);
        grid.writeTopology(os);
        gd.setBlockPos(os.tellp());

        // The leaves' buffers: the value mask, the byte, the selection mask
        // where both inactive values occur, the active values.
        using ValueT = typename LeafT::ValueType;
        constexpr size_t kChunk = size_t(1) << 18;
        constexpr size_t kMaxLeaf = 2 * sizeof(uint64_t) * kWords + 1 + sizeof(ValueT) * LeafT::SIZE;
        thread_local std::vector<char> out(kChunk + kMaxLeaf);  // one file at a time per thread
        char* p = out.data();
        const auto flush = [&] {
            os.write(out.data(), std::streamsize(p - out.data()));
            p = out.data();
        };
        const auto put = [&p](const void* from, size_t n) { std::memcpy(p, from, n), p += n; };
        for (size_t l = 0; l < leaves.size(); ++l) {
            const LeafT& leaf = *leaves[l];
            if (!own[l]) {
                flush();
                leaf.writeBuffers(os, /*toHalf=*/false);
                continue;
            }
            uint64_t on[kWords];
            for (openvdb::Index w = 0; w < kWords; ++w) on[w] = leaf.valueMask().template getWord<uint64_t>(w);
            put(on, sizeof on);
            put(&codes[l], 1);
            if (codes[l] == openvdb::io::MASK_AND_NO_INACTIVE_VALS) put(&selects[l * kWords], sizeof on);
            const ValueT* values = leaf.buffer().data();
            for (openvdb::Index w = 0; w < kWords; ++w) {
                if (on[w] == ~uint64_t(0)) {
                    put(values + 64 * w, 64 * sizeof(ValueT));
                    continue;
                }
                for (uint64_t b = on[w]; b; b &= b - 1) put(values + 64 * w + __builtin_ctzll(b), sizeof(ValueT));
            }
            if (size_t(p - out.data()) >= kChunk) flush();
        }
        flush();
        gd.setEndPos(os.tellp());
        os.seekp(offsets_at, std::ios_base::beg);
        gd.writeStreamPos(os);
        gd.seekToEnd(os);
    }
};

}  // namespace fountain::vdb
