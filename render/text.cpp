// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
#include "render/text.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>

namespace recur3d {
namespace {

// ASCII 32..126, one glyph per entry: 7 rows of 5 bits, the top row in the highest byte, the
// left column in bit 4 (the HD44780 LCD character shapes).
constexpr std::array<std::uint64_t, 95> kFont{
    0x00000000000000ULL, 0x04040404000004ULL, 0x0A0A0A00000000ULL, 0x0A0A1F0A1F0A0AULL,  //   ! " #
    0x040F140E051E04ULL, 0x18190204081303ULL, 0x0C12140815120DULL, 0x0C040800000000ULL,  // $ % & '
    0x02040808080402ULL, 0x08040202020408ULL, 0x0004150E150400ULL, 0x0004041F040400ULL,  // ( ) * +
    0x000000000C0408ULL, 0x0000001F000000ULL, 0x00000000000C0CULL, 0x00010204081000ULL,  // , - . /
    0x0E11131519110EULL, 0x040C040404040EULL, 0x0E11010204081FULL, 0x1F02040201110EULL,  // 0 1 2 3
    0x02060A121F0202ULL, 0x1F101E0101110EULL, 0x0608101E11110EULL, 0x1F010204080808ULL,  // 4 5 6 7
    0x0E11110E11110EULL, 0x0E11110F01020CULL, 0x000C0C000C0C00ULL, 0x000C0C000C0408ULL,  // 8 9 : ;
    0x02040810080402ULL, 0x00001F001F0000ULL, 0x08040201020408ULL, 0x0E110102040004ULL,  // < = > ?
    0x0E11010D15150EULL, 0x0E1111111F1111ULL, 0x1E11111E11111EULL, 0x0E11101010110EULL,  // @ A B C
    0x1C12111111121CULL, 0x1F10101E10101FULL, 0x1F10101E101010ULL, 0x0E11101711110FULL,  // D E F G
    0x1111111F111111ULL, 0x0E04040404040EULL, 0x0702020202120CULL, 0x11121418141211ULL,  // H I J K
    0x1010101010101FULL, 0x111B1515111111ULL, 0x11111915131111ULL, 0x0E11111111110EULL,  // L M N O
    0x1E11111E101010ULL, 0x0E11111115120DULL, 0x1E11111E141211ULL, 0x0F10100E01011EULL,  // P Q R S
    0x1F040404040404ULL, 0x1111111111110EULL, 0x11111111110A04ULL, 0x1111111515150AULL,  // T U V W
    0x11110A040A1111ULL, 0x1111110A040404ULL, 0x1F01020408101FULL, 0x0E08080808080EULL,  // X Y Z [
    0x00100804020100ULL, 0x0E02020202020EULL, 0x040A1100000000ULL, 0x0000000000001FULL,  // \ ] ^ _
    0x08040200000000ULL, 0x00000E010F110FULL, 0x1010161911111EULL, 0x00000E1010110EULL,  // ` a b c
    0x01010D1311110FULL, 0x00000E111F100EULL, 0x0609081C080808ULL, 0x000F11110F010EULL,  // d e f g
    0x10101619111111ULL, 0x04000C0404040EULL, 0x0200060202120CULL, 0x10101214181412ULL,  // h i j k
    0x0C04040404040EULL, 0x00001A15151111ULL, 0x00001619111111ULL, 0x00000E1111110EULL,  // l m n o
    0x00001E111E1010ULL, 0x00000D130F0101ULL, 0x00001619101010ULL, 0x00000E100E011EULL,  // p q r s
    0x08081C08080906ULL, 0x0000111111130DULL, 0x00001111110A04ULL, 0x0000111115150AULL,  // t u v w
    0x0000110A040A11ULL, 0x000011110F010EULL, 0x00001F0204081FULL, 0x02040408040402ULL,  // x y z {
    0x04040404040404ULL, 0x08040402040408ULL, 0x00000815020000ULL,                       // | } ~
};

bool font_pixel(char ch, int row, int col) {
    const auto c = static_cast<unsigned char>(ch);
    const std::uint64_t glyph = (c >= 32 && c <= 126) ? kFont[c - 32] : kFont['?' - 32];
    return ((glyph >> (8 * (6 - row))) >> (4 - col)) & 1U;
}

}  // namespace

int text_width(std::string_view text, int scale) {
    if (text.empty()) return 0;
    return (static_cast<int>(text.size()) * kGlyphAdvance - 1) * scale;
}

void fill_rect(Image& image, int x0, int y0, int w, int h, Rgb colour) {
    const int xa = std::max(0, x0), xb = std::min(image.width, x0 + w);
    const int ya = std::max(0, y0), yb = std::min(image.height, y0 + h);
    for (int y = ya; y < yb; ++y) {
        for (int x = xa; x < xb; ++x) {
            const std::size_t k =
                3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) +
                     static_cast<std::size_t>(x));
            image.rgb[k] = colour[0];
            image.rgb[k + 1] = colour[1];
            image.rgb[k + 2] = colour[2];
        }
    }
}

void draw_text(Image& image, std::string_view text, int x0, int y0, int scale, Rgb colour) {
    if (scale < 1) throw std::invalid_argument("text scale must be >= 1");
    int pen = x0;
    for (const char ch : text) {
        for (int row = 0; row < kGlyphHeight; ++row)
            for (int col = 0; col < 5; ++col)
                if (font_pixel(ch, row, col))
                    fill_rect(image, pen + col * scale, y0 + row * scale, scale, scale, colour);
        pen += kGlyphAdvance * scale;
    }
}

}  // namespace recur3d
