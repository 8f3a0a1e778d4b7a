// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The HTML writer of `recur3d view`: escaping (titles and labels with </script>, quotes and
// ampersands), base64 against RFC 4648's vectors and a decoder written here, and the embedded
// arrays: their sizes (base64 length 4·ceil(bytes/3)), types and contents.
#include "pipeline/view_page.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <string>
#include <tuple>
#include <vector>

namespace recur3d::pipeline {
namespace {

constexpr std::string_view kTemplate =
    "<!doctype html><html><head><title>__RECUR3D_TITLE__</title></head><body>"
    "<!--RECUR3D_DATA--><script>/* viewer */</script></body></html>";

// An independent base64 decoder (RFC 4648, padding required).
std::vector<std::uint8_t> decode_base64(const std::string& text) {
    const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    EXPECT_EQ(text.size() % 4, 0u);
    std::vector<std::uint8_t> out;
    for (std::size_t i = 0; i + 4 <= text.size(); i += 4) {
        std::uint32_t v = 0;
        int pad = 0;
        for (std::size_t k = 0; k < 4; ++k) {
            const char c = text[i + k];
            std::uint32_t d = 0;
            if (c == '=') {
                ++pad;
            } else {
                const auto at = alphabet.find(c);
                EXPECT_NE(at, std::string::npos) << "not a base64 character: " << c;
                d = static_cast<std::uint32_t>(at);
            }
            v = (v << 6) | d;
        }
        out.push_back(static_cast<std::uint8_t>(v >> 16));
        if (pad < 2) out.push_back(static_cast<std::uint8_t>(v >> 8));
        if (pad < 1) out.push_back(static_cast<std::uint8_t>(v));
    }
    return out;
}

std::vector<std::uint8_t> bytes_of(std::string_view s) { return {s.begin(), s.end()}; }

// The element `<script ... id="ID" ...>TEXT</script>` of a page: its attributes and text.
struct Element {
    std::map<std::string, std::string> attributes;
    std::string text;
};
Element element(const std::string& html, const std::string& id) {
    const std::size_t at = html.find("id=\"" + id + "\"");
    EXPECT_NE(at, std::string::npos) << id;
    const std::size_t open = html.rfind("<script", at);
    const std::size_t close_tag = html.find('>', at);
    const std::size_t end = html.find("</script>", close_tag);
    Element e;
    const std::string tag = html.substr(open, close_tag - open);
    for (std::size_t p = tag.find("data-"); p != std::string::npos; p = tag.find("data-", p + 1)) {
        const std::size_t eq = tag.find("=\"", p), q = tag.find('"', eq + 2);
        e.attributes[tag.substr(p, eq - p)] = tag.substr(eq + 2, q - eq - 2);
    }
    e.text = html.substr(close_tag + 1, end - close_tag - 1);
    return e;
}

// JSON is YAML 1.2 flow style: yaml-cpp is the independent parser of the page's data.
YAML::Node meta_of(const std::string& html) {
    return YAML::Load(element(html, "recur3d-meta").text);
}

std::size_t occurrences(const std::string& s, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
    return n;
}

ViewLayer layer(const std::string& key, std::size_t n, std::uint16_t id_step) {
    ViewLayer l;
    l.key = key;
    l.label = key;
    for (std::size_t i = 0; i < n; ++i) {
        l.points.emplace_back(static_cast<float>(i) * 0.5f + 10.0f, -static_cast<float>(i),
                              static_cast<float>(i % 7) * 0.25f);
        if (id_step > 0) l.ids.push_back(static_cast<std::uint16_t>((i * id_step) % 60000));
    }
    return l;
}

TEST(Base64, Rfc4648Vectors) {
    EXPECT_EQ(base64_encode(bytes_of("")), "");
    EXPECT_EQ(base64_encode(bytes_of("f")), "Zg==");
    EXPECT_EQ(base64_encode(bytes_of("fo")), "Zm8=");
    EXPECT_EQ(base64_encode(bytes_of("foo")), "Zm9v");
    EXPECT_EQ(base64_encode(bytes_of("foob")), "Zm9vYg==");
    EXPECT_EQ(base64_encode(bytes_of("fooba")), "Zm9vYmE=");
    EXPECT_EQ(base64_encode(bytes_of("foobar")), "Zm9vYmFy");
}

TEST(Base64, EveryByteValueAndLengthRoundTrips) {
    std::vector<std::uint8_t> all(256);
    for (int i = 0; i < 256; ++i)
        all[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(255 - i);
    for (std::size_t n = 0; n <= all.size(); ++n) {
        const std::vector<std::uint8_t> part(all.begin(),
                                             all.begin() + static_cast<std::ptrdiff_t>(n));
        const std::string text = base64_encode(part);
        ASSERT_EQ(text.size(), 4 * ((n + 2) / 3)) << n;
        ASSERT_EQ(decode_base64(text), part) << n;
    }
}

TEST(JsonString, SafeInsideAScriptElement) {
    const std::string s = json_string("a</script><!-- \"q\" 'x' & \\ \n\t\x01");
    EXPECT_EQ(s, "\"a\\u003c/script\\u003e\\u003c!-- \\\"q\\\" 'x' \\u0026 \\\\ \\n\\t\\u0001\"");
    EXPECT_EQ(s.find('<'), std::string::npos);
    EXPECT_EQ(s.find('>'), std::string::npos);
    EXPECT_EQ(s.find('&'), std::string::npos);
    // What a JSON parser reads back is the text itself.
    EXPECT_EQ(YAML::Load(s).as<std::string>(), "a</script><!-- \"q\" 'x' & \\ \n\t\x01");
}

TEST(JsonString, Utf8KeptLineSeparatorsEscapedInvalidBytesReplaced) {
    EXPECT_EQ(json_string("\xc3\xa9\xe2\x80\x94\xf0\x9f\x99\x82"),
              "\"\xc3\xa9\xe2\x80\x94\xf0\x9f\x99\x82\"");
    EXPECT_EQ(json_string("\xe2\x80\xa8\xe2\x80\xa9"), "\"\\u2028\\u2029\"");
    EXPECT_EQ(json_string("a\xff"
                          "b\xc3"),
              "\"a\\ufffdb\\ufffd\"");
    EXPECT_EQ(json_string("\xed\xa0\x80"), "\"\\ufffd\\ufffd\\ufffd\"");  // a UTF-16 surrogate
}

TEST(HtmlText, CharacterReferences) {
    EXPECT_EQ(html_text("a<b>&\"c\"'d"), "a&lt;b&gt;&amp;&quot;c&quot;&#39;d");
    EXPECT_EQ(html_text("</title><script>"), "&lt;/title&gt;&lt;script&gt;");
}

TEST(ViewOrder, APermutationFixedBySeed) {
    const auto a = view_order(1000, 7), b = view_order(1000, 7), c = view_order(1000, 8);
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c);
    std::vector<std::uint32_t> sorted = a;
    std::sort(sorted.begin(), sorted.end());
    for (std::uint32_t i = 0; i < 1000; ++i) ASSERT_EQ(sorted[i], i);
    // Shuffled: the first tenth is spread over the whole range, not a block.
    const auto top = *std::max_element(a.begin(), a.begin() + 100);
    const auto bottom = *std::min_element(a.begin(), a.begin() + 100);
    EXPECT_GT(top, 800u);
    EXPECT_LT(bottom, 200u);
    EXPECT_TRUE(view_order(0, 1).empty());
    EXPECT_EQ(view_order(1, 1), std::vector<std::uint32_t>{0});
}

TEST(RenderViewPage, EscapesTitleAndLabels) {
    ViewPage page;
    page.title = "room </script><!-- \"a\" & 'b'";
    page.subtitle = "model: x&y.h5\ninput: </script>.pcd";
    ViewLayer l = layer("original", 4, 0);
    l.label = "scan </script> \"1\" & <b>";
    page.layers.push_back(l);
    page.scans = {{"s</script>&\"", 4}};
    page.metrics = {{"|A| </script>", "12 & \"more\""}};
    const std::string html = render_view_page(page, kTemplate);

    EXPECT_NE(
        html.find("<title>room &lt;/script&gt;&lt;!-- &quot;a&quot; &amp; &#39;b&#39;</title>"),
        std::string::npos);
    // The only "</script" are the ends of the page's own script elements: the meta, one per
    // array (positions of the one layer, word points, instance words, instance transforms)
    // and the template's.
    EXPECT_EQ(occurrences(html, "</script"), 1u + 4u + 1u);
    EXPECT_EQ(occurrences(html, "<!--"), 0u);
    const YAML::Node meta = meta_of(html);
    EXPECT_EQ(meta["format"].as<std::string>(), "recur3d.view");
    EXPECT_EQ(meta["title"].as<std::string>(), page.title);
    EXPECT_EQ(meta["subtitle"].as<std::string>(), page.subtitle);
    EXPECT_EQ(meta["layers"][0]["label"].as<std::string>(), l.label);
    EXPECT_EQ(meta["scans"][0]["name"].as<std::string>(), "s</script>&\"");
    EXPECT_EQ(meta["metrics"][0][0].as<std::string>(), "|A| </script>");
    EXPECT_EQ(meta["metrics"][0][1].as<std::string>(), "12 & \"more\"");
}

TEST(RenderViewPage, ArraySizesTypesAndContents) {
    for (const std::size_t n : {0u, 1u, 2u, 3u, 4u, 1000u}) {
        ViewPage page;
        page.layers.push_back(layer("small_ids", n, 1));   // ids < 256 when n < 256: uint8
        page.layers.push_back(layer("large_ids", n, 97));  // ids up to 60000: uint16 (n > 3)
        page.layers.push_back(layer("plain", n, 0));
        const std::string html = render_view_page(page, kTemplate);
        const YAML::Node meta = meta_of(html);
        const Eigen::Vector3d centre(meta["centre"][0].as<double>(), meta["centre"][1].as<double>(),
                                     meta["centre"][2].as<double>());
        for (const ViewLayer& l : page.layers) {
            SCOPED_TRACE(l.key + " n=" + std::to_string(n));
            const Element xyz = element(html, "recur3d-blob-" + l.key + "_xyz");
            const std::size_t bytes = std::stoul(xyz.attributes.at("data-bytes"));
            EXPECT_EQ(bytes, 12 * n);
            EXPECT_EQ(xyz.attributes.at("data-type"), "float32");
            EXPECT_EQ(std::stoul(xyz.attributes.at("data-length")), 3 * n);
            EXPECT_EQ(xyz.text.size(), 4 * ((bytes + 2) / 3));
            const std::vector<std::uint8_t> raw = decode_base64(xyz.text);
            ASSERT_EQ(raw.size(), bytes);
            std::vector<float> f(3 * n);
            if (n) std::memcpy(f.data(), raw.data(), raw.size());

            std::vector<std::uint16_t> ids;
            const bool has_ids = !l.ids.empty();
            if (has_ids) {
                const Element e = element(html, "recur3d-blob-" + l.key + "_ids");
                const std::uint16_t max_id = *std::max_element(l.ids.begin(), l.ids.end());
                const std::string type = max_id < 256 ? "uint8" : "uint16";
                EXPECT_EQ(e.attributes.at("data-type"), type);
                const std::size_t id_bytes = n * (type == "uint8" ? 1 : 2);
                EXPECT_EQ(std::stoul(e.attributes.at("data-bytes")), id_bytes);
                EXPECT_EQ(e.text.size(), 4 * ((id_bytes + 2) / 3));
                const std::vector<std::uint8_t> r = decode_base64(e.text);
                ASSERT_EQ(r.size(), id_bytes);
                for (std::size_t i = 0; i < n; ++i)
                    ids.push_back(type == "uint8"
                                      ? r[i]
                                      : static_cast<std::uint16_t>(r[2 * i] | (r[2 * i + 1] << 8)));
            } else {
                EXPECT_EQ(html.find("recur3d-blob-" + l.key + "_ids"), std::string::npos);
            }
            // The same (point, id) pairs, relative to the centre, in some order.
            using Row = std::tuple<float, float, float, int>;
            std::vector<Row> want, got;
            for (std::size_t i = 0; i < n; ++i) {
                const Eigen::Vector3f r = (l.points[i].cast<double>() - centre).cast<float>();
                want.emplace_back(r.x(), r.y(), r.z(), has_ids ? l.ids[i] : -1);
                got.emplace_back(f[3 * i], f[3 * i + 1], f[3 * i + 2], has_ids ? ids[i] : -1);
            }
            std::sort(want.begin(), want.end());
            std::sort(got.begin(), got.end());
            EXPECT_EQ(got, want);
        }
    }
}

TEST(RenderViewPage, WordsAndInstances) {
    ViewPage page;
    page.layers.push_back(layer("reconstruction", 10, 1));
    page.words.push_back({3, 2, {Point3f(0.1f, 0.0f, 0.0f), Point3f(0.0f, 0.1f, 0.0f)}});
    page.words.push_back({7, 1, {Point3f(0.0f, 0.0f, 0.1f)}});
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(12.0, -3.0, 1.0);
    page.instances = {{3, T}, {3, T}, {7, T}};
    page.most_frequent_word = 3;
    const std::string html = render_view_page(page, kTemplate);
    const YAML::Node meta = meta_of(html);
    EXPECT_EQ(meta["mostFrequentWord"].as<int>(), 3);
    EXPECT_EQ(meta["words"][1]["id"].as<int>(), 7);
    EXPECT_EQ(meta["words"][1]["offset"].as<int>(), 2);
    const Element wp = element(html, "recur3d-blob-word_points");
    EXPECT_EQ(std::stoul(wp.attributes.at("data-bytes")), 3u * 12u);
    const Element iw = element(html, "recur3d-blob-instance_words");
    EXPECT_EQ(decode_base64(iw.text), (std::vector<std::uint8_t>{3, 0, 3, 0, 7, 0}));
    const Element it = element(html, "recur3d-blob-instance_transforms");
    const std::vector<std::uint8_t> raw = decode_base64(it.text);
    ASSERT_EQ(raw.size(), 3u * 12u * 4u);
    std::vector<float> t(36);
    std::memcpy(t.data(), raw.data(), raw.size());
    const double cx = meta["centre"][0].as<double>();
    EXPECT_FLOAT_EQ(t[0], 1.0f);  // row-major rotation, then the translation minus the centre
    EXPECT_FLOAT_EQ(t[4], 1.0f);
    EXPECT_FLOAT_EQ(t[9], static_cast<float>(12.0 - cx));
}

TEST(RenderViewPage, RefusesBadInput) {
    ViewPage page;
    page.layers.push_back(layer("ok", 3, 1));
    EXPECT_THROW(render_view_page(page, "<title></title><!--RECUR3D_DATA-->"),
                 std::invalid_argument);
    EXPECT_THROW(render_view_page(page, "__RECUR3D_TITLE__ __RECUR3D_TITLE__ <!--RECUR3D_DATA-->"),
                 std::invalid_argument);
    ViewPage bad_key = page;
    bad_key.layers[0].key = "Bad Key";
    EXPECT_THROW(render_view_page(bad_key, kTemplate), std::invalid_argument);
    ViewPage twice = page;
    twice.layers.push_back(page.layers[0]);
    EXPECT_THROW(render_view_page(twice, kTemplate), std::invalid_argument);
    ViewPage short_ids = page;
    short_ids.layers[0].ids.pop_back();
    EXPECT_THROW(render_view_page(short_ids, kTemplate), std::invalid_argument);
    ViewPage big_word = page;
    big_word.words.push_back({kViewNoWord, 1, {}});
    EXPECT_THROW(render_view_page(big_word, kTemplate), std::invalid_argument);
}

}  // namespace
}  // namespace recur3d::pipeline
