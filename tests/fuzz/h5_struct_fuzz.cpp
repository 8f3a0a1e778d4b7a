// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Fuzz target: valid HDF5 files with hostile contents. Byte mutations of an .h5 file mostly break
// HDF5's own checksums, so the readers rarely see a file that opens but lies; this target makes
// such files. It starts from one of four valid files written by our own writers (a data set, a
// features file, a model file, a checkpoint) and applies the operations the input describes:
// replace a dataset with another element type, rank or extent (up to 2^40 rows declared with
// nothing stored: a chunked dataset left at its fill value), overwrite bytes of a dataset, give
// an attribute another type or a special value (inf, nan, −1, 2^64 − 1, …), delete an object or
// attribute. Then every reader runs on the result, as dataset_h5, features_h5 and model_h5 do.
#include <fuzzer/FuzzedDataProvider.h>
#include <hdf5.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "io/dataset_reader.hpp"
#include "io/features_file.hpp"
#include "io/hdf5_dataset.hpp"
#include "io/model_file.hpp"
#include "pipeline/config.hpp"
#include "pipeline/evaluation.hpp"
#include "stages/reconstruction.hpp"
#include "tests/fuzz/fuzz_support.hpp"

using namespace recur3d;

namespace {

struct Template {
    std::string path;
    std::vector<std::string> datasets;
    std::vector<std::string> objects;                             // groups and datasets
    std::vector<std::pair<std::string, std::string>> attributes;  // (object, name)
};

Dataset tiny_dataset() {
    Dataset d;
    d.name = "tiny";
    for (int s = 0; s < 2; ++s) {
        Scan scan;
        scan.name = "scan" + std::to_string(s);
        scan.source = "fuzz";
        scan.alpha_h_rad = scan.alpha_v_rad = 0.01;
        scan.alpha_source = "config";
        for (int i = 0; i < 12; ++i)
            scan.points.emplace_back(1.0F + 0.1F * static_cast<float>(i),
                                     0.5F * static_cast<float>(s), 0.2F);
        scan.raw_points = scan.points.size();
        scan.T_world_sensor.translation() = Eigen::Vector3d(0.5 * s, 0, 0);
        d.scans.push_back(scan);
    }
    return d;
}

DatasetFeatures tiny_features() {
    DatasetFeatures d;
    d.scan_begin = {0};
    for (std::uint32_t s = 0; s < 2; ++s) {
        for (std::uint32_t k = 0; k < 3; ++k) {
            Feature f;
            f.T_world_feature = Eigen::Translation3d(0.1 * k, s, 0.3) *
                                Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d::UnitZ());
            f.descriptor = {0.1F, -0.2F, 0.3F, 0.0F};
            f.scan = s;
            f.point_index = k;
            f.support = 5 + k;
            d.features.push_back(f);
        }
        FeatureCounts c;
        c.points = 12;
        c.uniform = 3;
        d.scans.push_back(c);
        d.scan_begin.push_back(d.features.size());
    }
    return d;
}

io::ModelFile tiny_model() {
    io::ModelFile m;
    m.alphabet.delta_m = 0.1;
    m.alphabet.patch_size = 2;
    for (int w = 0; w < 3; ++w) {
        Word word;
        word.descriptor = {0.0F, 0.5F, -0.5F, 1.0F};
        for (int i = 0; i < 4 + w; ++i)
            word.points.emplace_back(0.02F * static_cast<float>(i), 0.01F * static_cast<float>(w),
                                     0.0F);
        word.source_feature = static_cast<std::uint32_t>(w);
        m.alphabet.words.push_back(word);
    }
    for (const std::uint32_t w : {0U, 2U, 1U, 2U}) {
        Instance inst;
        inst.word = w;
        inst.T_world_word.translation() = Eigen::Vector3d(0.3 * w, 0.1, 0);
        inst.feature = w;
        m.model.instances.push_back(inst);
    }
    m.epsilon_m = 0.01;
    m.history.push_back(RoundRecord{0, 0, 0, 100.0, -40.0, 0, 0, 0, -1, 0});
    m.history.push_back(RoundRecord{1, 1, 1, 80.0, -30.0, 3, 4, 50, 1, 0});
    m.accepted_features = {1};
    m.has_metrics = true;
    m.has_reduction = true;
    m.timings_s = {{"features", 0.5}, {"total", 1.0}};
    m.command = "learn";
    m.config_yaml = pipeline::to_yaml(pipeline::PipelineConfig{});
    m.input_name = "tiny";
    m.input_points = 24;
    return m;
}

io::Checkpoint tiny_checkpoint() {
    io::Checkpoint c;
    c.config_yaml = pipeline::to_yaml(pipeline::PipelineConfig{});
    c.input_path = "tiny.h5";
    c.history.push_back(RoundRecord{0, 0, 0, 100.0, -40.0, 0, 0, 0, -1, 0});
    c.history.push_back(RoundRecord{1, 1, 1, 80.0, -30.0, 3, 4, 50, 4, 0});
    c.accepted_features = {4};
    c.progress = {1, 1, 0};
    return c;
}

// Every group, dataset and attribute of a file, for the operations to pick from.
void index_file(Template& t) {
    const hid_t f = H5Fopen(t.path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    struct Ctx {
        Template* t;
        hid_t file;
    } ctx{&t, f};
    auto attrs_of = [](hid_t file, const std::string& object, Template& tt) {
        const hid_t o = H5Oopen(file, object.c_str(), H5P_DEFAULT);
        hsize_t idx = 0;
        struct A {
            Template* t;
            std::string object;
        } a{&tt, object};
        H5Aiterate2(
            o, H5_INDEX_NAME, H5_ITER_INC, &idx,
            [](hid_t, const char* name, const H5A_info_t*, void* p) -> herr_t {
                auto* aa = static_cast<A*>(p);
                aa->t->attributes.emplace_back(aa->object, name);
                return 0;
            },
            &a);
        H5Oclose(o);
    };
    attrs_of(f, "/", t);
    H5Ovisit2(
        f, H5_INDEX_NAME, H5_ITER_INC,
        [](hid_t, const char* name, const H5O_info_t* info, void* p) -> herr_t {
            auto* c = static_cast<Ctx*>(p);
            if (std::string(name) == ".") return 0;
            const std::string path = std::string("/") + name;
            c->t->objects.push_back(path);
            if (info->type == H5O_TYPE_DATASET) c->t->datasets.push_back(path);
            return 0;
        },
        &ctx, H5O_INFO_BASIC);
    for (const auto& o : std::vector<std::string>(t.objects)) attrs_of(f, o, t);
    H5Fclose(f);
}

std::vector<Template>& templates() {
    static std::vector<Template> all = [] {
        std::vector<Template> t(4);
        const auto dir = fuzz::scratch_dir();
        t[0].path = (dir / "t_dataset.h5").string();
        io::write_dataset_h5(t[0].path, tiny_dataset(), "seed: 1\n");
        t[1].path = (dir / "t_features.h5").string();
        io::FeaturesFileInfo info;
        info.dataset_name = "tiny";
        info.delta_m = 0.1;
        info.patch_size = 2;
        info.config_yaml = "seed: 1\n";
        io::write_features_h5(t[1].path, tiny_features(), info);
        t[2].path = (dir / "t_model.h5").string();
        io::write_model_file(t[2].path, tiny_model());
        t[3].path = (dir / "t_checkpoint.h5").string();
        io::write_checkpoint(t[3].path, tiny_checkpoint());
        for (Template& x : t) index_file(x);
        return t;
    }();
    return all;
}

hid_t element_type(int k) {
    const hid_t types[] = {H5T_NATIVE_FLOAT, H5T_NATIVE_DOUBLE, H5T_NATIVE_INT32, H5T_NATIVE_UINT32,
                           H5T_NATIVE_UINT8, H5T_NATIVE_INT64,  H5T_NATIVE_UINT64};
    return types[k];
}

double special_double(FuzzedDataProvider& in) {
    switch (in.ConsumeIntegralInRange(0, 9)) {
        case 0:
            return std::numeric_limits<double>::infinity();
        case 1:
            return -std::numeric_limits<double>::infinity();
        case 2:
            return std::numeric_limits<double>::quiet_NaN();
        case 3:
            return -1.0;
        case 4:
            return 0.0;
        case 5:
            return 1e300;
        case 6:
            return 1e-300;
        default:
            return in.ConsumeFloatingPoint<double>();
    }
}

std::uint64_t special_u64(FuzzedDataProvider& in) {
    switch (in.ConsumeIntegralInRange(0, 6)) {
        case 0:
            return 0;
        case 1:
            return std::numeric_limits<std::uint64_t>::max();
        case 2:
            return std::uint64_t{1} << 63;
        case 3:
            return 0xFFFFFFFFULL;
        case 4:
            return std::uint64_t{1} << 40;
        default:
            return in.ConsumeIntegralInRange<std::uint64_t>(0, 64);
    }
}

void replace_attribute(hid_t file,
                       const std::string& object,
                       const std::string& name,
                       FuzzedDataProvider& in) {
    const hid_t o = H5Oopen(file, object.c_str(), H5P_DEFAULT);
    if (o < 0) return;
    if (H5Aexists(o, name.c_str()) > 0) H5Adelete(o, name.c_str());
    const int kind = in.ConsumeIntegralInRange(0, 5);
    const hid_t scalar = H5Screate(H5S_SCALAR);
    if (kind == 0) {
        const double v = special_double(in);
        const hid_t a =
            H5Acreate2(o, name.c_str(), H5T_NATIVE_DOUBLE, scalar, H5P_DEFAULT, H5P_DEFAULT);
        H5Awrite(a, H5T_NATIVE_DOUBLE, &v);
        H5Aclose(a);
    } else if (kind == 1 || kind == 2) {
        const std::uint64_t v = special_u64(in);
        const hid_t t = kind == 1 ? H5T_NATIVE_UINT64 : H5T_NATIVE_INT64;
        const hid_t a = H5Acreate2(o, name.c_str(), t, scalar, H5P_DEFAULT, H5P_DEFAULT);
        H5Awrite(a, t, &v);
        H5Aclose(a);
    } else if (kind == 3) {
        std::string v = in.ConsumeRandomLengthString(256);
        if (in.ConsumeBool()) v = pipeline::to_yaml(pipeline::PipelineConfig{}) + v;
        const hid_t t = H5Tcopy(H5T_C_S1);
        H5Tset_size(t, std::max<std::size_t>(1, v.size()));
        v.resize(std::max<std::size_t>(1, v.size()), '\0');
        const hid_t a = H5Acreate2(o, name.c_str(), t, scalar, H5P_DEFAULT, H5P_DEFAULT);
        H5Awrite(a, t, v.data());
        H5Aclose(a);
        H5Tclose(t);
    } else if (kind == 4) {
        const std::string v = in.ConsumeRandomLengthString(64);
        const char* p = v.c_str();
        const hid_t t = H5Tcopy(H5T_C_S1);
        H5Tset_size(t, H5T_VARIABLE);
        const hid_t a = H5Acreate2(o, name.c_str(), t, scalar, H5P_DEFAULT, H5P_DEFAULT);
        H5Awrite(a, t, &p);
        H5Aclose(a);
        H5Tclose(t);
    } else {
        std::vector<double> v(in.ConsumeIntegralInRange<std::size_t>(0, 20));
        for (double& x : v) x = special_double(in);
        const hsize_t n = v.size();
        const hid_t space = H5Screate_simple(1, &n, nullptr);
        const hid_t a =
            H5Acreate2(o, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
        if (n > 0) H5Awrite(a, H5T_NATIVE_DOUBLE, v.data());
        H5Aclose(a);
        H5Sclose(space);
    }
    H5Sclose(scalar);
    H5Oclose(o);
}

void replace_dataset(hid_t file, const std::string& path, FuzzedDataProvider& in) {
    H5Ldelete(file, path.c_str(), H5P_DEFAULT);
    const hid_t type = element_type(in.ConsumeIntegralInRange(0, 6));
    const int rank = in.ConsumeIntegralInRange(0, 3);
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    const bool declared_only = in.ConsumeBool();
    // Declared only: up to 2^40 rows of up to 20 columns, nothing stored.
    for (std::size_t i = 0; i < dims.size(); ++i)
        dims[i] = declared_only && i == 0 ? (hsize_t{1} << in.ConsumeIntegralInRange(0, 40))
                                          : in.ConsumeIntegralInRange<hsize_t>(0, 20);
    const hid_t space = H5Screate_simple(rank, dims.data(), nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    if (declared_only && rank > 0) {
        // Chunks of up to 1024 rows: 1-element chunks make HDF5 itself (deflating each one when
        // poke_dataset writes) take seconds, which is the harness's time, not the readers'.
        std::vector<hsize_t> chunk(dims.size(), 1);
        for (std::size_t i = 0; i < dims.size(); ++i)
            chunk[i] = std::clamp<hsize_t>(dims[i], 1, i == 0 ? 1024 : 20);
        H5Pset_chunk(dcpl, rank, chunk.data());
        if (in.ConsumeBool()) H5Pset_deflate(dcpl, 1);
    }
    const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    const hid_t d = H5Dcreate2(file, path.c_str(), type, space, lcpl, dcpl, H5P_DEFAULT);
    if (d >= 0 && !declared_only) {
        std::size_t n = H5Tget_size(type);
        for (const hsize_t x : dims) n *= x;
        std::vector<std::uint8_t> bytes = in.ConsumeBytes<std::uint8_t>(n);
        bytes.resize(n, 0);
        if (n > 0) H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
    }
    if (d >= 0) H5Dclose(d);
    H5Pclose(lcpl);
    H5Pclose(dcpl);
    H5Sclose(space);
}

void poke_dataset(hid_t file, const std::string& path, FuzzedDataProvider& in) {
    const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    if (d < 0) return;
    const hid_t type = H5Dget_type(d);
    const hid_t space = H5Dget_space(d);
    const hssize_t n = H5Sget_simple_extent_npoints(space);
    const std::size_t bytes = static_cast<std::size_t>(n) * H5Tget_size(type);
    if (n > 0 && bytes <= (1U << 16)) {
        std::vector<std::uint8_t> v(bytes);
        H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
        const auto count = in.ConsumeIntegralInRange<std::size_t>(1, 16);
        for (std::size_t i = 0; i < count; ++i)
            v[in.ConsumeIntegralInRange<std::size_t>(0, bytes - 1)] =
                in.ConsumeIntegral<std::uint8_t>();
        H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    }
    H5Sclose(space);
    H5Tclose(type);
    H5Dclose(d);
}

template <class T>
const T& pick(FuzzedDataProvider& in, const std::vector<T>& v) {
    return v[in.ConsumeIntegralInRange<std::size_t>(0, v.size() - 1)];
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    fuzz::quiet();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    templates();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    FuzzedDataProvider in(data, size);
    const Template& t = templates()[in.ConsumeIntegralInRange<std::size_t>(0, 3)];
    const std::string path = (fuzz::scratch_dir() / "file.h5").string();
    std::filesystem::copy_file(t.path, path, std::filesystem::copy_options::overwrite_existing);
    {
        const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
        for (int op = 0; op < 8 && in.remaining_bytes() > 0; ++op) {
            switch (in.ConsumeIntegralInRange(0, 4)) {
                case 0:
                    replace_dataset(f, pick(in, t.datasets), in);
                    break;
                case 1:
                    poke_dataset(f, pick(in, t.datasets), in);
                    break;
                case 2: {
                    const auto& [object, name] = pick(in, t.attributes);
                    replace_attribute(f, object, name, in);
                    break;
                }
                case 3: {
                    const auto& [object, name] = pick(in, t.attributes);
                    const hid_t o = H5Oopen(f, object.c_str(), H5P_DEFAULT);
                    if (o >= 0) {
                        H5Adelete(o, name.c_str());
                        H5Oclose(o);
                    }
                    break;
                }
                default:
                    H5Ldelete(f, pick(in, t.objects).c_str(), H5P_DEFAULT);
                    break;
            }
        }
        H5Fclose(f);
    }
    fuzz::expect_clean([&] { io::read_dataset(path); });
    fuzz::expect_clean([&] { io::read_features_h5(path); });
    fuzz::expect_clean([&] {
        const io::ModelFile m = io::read_model_file(path);
        pipeline::model_config(m, path);
        reconstruct(m.alphabet, m.model, m.epsilon_m);
    });
    fuzz::expect_clean([&] { io::read_alphabet(path); });
    fuzz::expect_clean([&] { io::read_checkpoint(path); });
    return 0;
}
