/* dxl_proto.c - see dxl_proto.h. */
#include "dxl_proto.h"

#include <string.h>

uint16_t wr_dxl_crc(uint16_t crc, const uint8_t *p, size_t n)
{
    size_t i;
    int b;
    for (i = 0; i < n; i++) {
        crc ^= (uint16_t)(p[i] << 8);
        for (b = 0; b < 8; b++)
            crc = (uint16_t)(crc & 0x8000 ? (crc << 1) ^ 0x8005 : crc << 1);
    }
    return crc;
}

size_t wr_dxl_packet(uint8_t *out, size_t cap, uint8_t id, uint8_t instruction, const uint8_t *param, size_t n)
{
    /* the unstuffed bytes from the length on, where the pattern is looked for */
    uint8_t raw[WR_DXL_MAX_PACKET];
    size_t k, o = 7, len;
    uint16_t crc;
    if (n + 3 > sizeof raw || cap < 10)
        return 0;
    raw[0] = (uint8_t)(n + 3);
    raw[1] = (uint8_t)((n + 3) >> 8);
    raw[2] = instruction;
    if (n)
        memcpy(raw + 3, param, n);
    out[0] = 0xff;
    out[1] = 0xff;
    out[2] = 0xfd;
    out[3] = 0;
    out[4] = id;
    for (k = 2; k < n + 3; k++) {
        if (o + 3 > cap)
            return 0;
        out[o++] = raw[k];
        if (raw[k] == 0xfd && raw[k - 1] == 0xff && raw[k - 2] == 0xff)
            out[o++] = 0xfd;
    }
    len = o - 7 + 2; /* instruction, parameters, stuffing, CRC */
    out[5] = (uint8_t)len;
    out[6] = (uint8_t)(len >> 8);
    crc = wr_dxl_crc(0, out, o);
    out[o++] = (uint8_t)crc;
    out[o++] = (uint8_t)(crc >> 8);
    return o;
}

static void put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

size_t wr_dxl_sync_write(uint8_t *out, size_t cap, uint16_t addr, uint16_t len, const uint8_t *ids, int n,
                         const uint8_t *data)
{
    uint8_t p[WR_DXL_MAX_PACKET];
    size_t m = 4;
    int k;
    if (n < 1 || 4 + (size_t)n * (1 + (size_t)len) > sizeof p)
        return 0;
    put16(p, addr);
    put16(p + 2, len);
    for (k = 0; k < n; k++) {
        p[m++] = ids[k];
        memcpy(p + m, data + (size_t)k * len, len);
        m += len;
    }
    return wr_dxl_packet(out, cap, WR_DXL_BROADCAST, WR_DXL_SYNC_WRITE, p, m);
}

size_t wr_dxl_sync_read(uint8_t *out, size_t cap, uint16_t addr, uint16_t len, const uint8_t *ids, int n)
{
    uint8_t p[4 + WR_DXL_MAX_ID + 1];
    if (n < 1 || n > WR_DXL_MAX_ID + 1)
        return 0;
    put16(p, addr);
    put16(p + 2, len);
    memcpy(p + 4, ids, (size_t)n);
    return wr_dxl_packet(out, cap, WR_DXL_BROADCAST, WR_DXL_SYNC_READ, p, 4 + (size_t)n);
}

size_t wr_dxl_read(uint8_t *out, size_t cap, uint8_t id, uint16_t addr, uint16_t len)
{
    uint8_t p[4];
    put16(p, addr);
    put16(p + 2, len);
    return wr_dxl_packet(out, cap, id, WR_DXL_READ, p, 4);
}

size_t wr_dxl_write(uint8_t *out, size_t cap, uint8_t id, uint16_t addr, const uint8_t *data, uint16_t len)
{
    uint8_t p[WR_DXL_MAX_PACKET];
    if (2 + (size_t)len > sizeof p)
        return 0;
    put16(p, addr);
    memcpy(p + 2, data, len);
    return wr_dxl_packet(out, cap, id, WR_DXL_WRITE, p, 2 + (size_t)len);
}

static size_t find_header(const uint8_t *b, size_t len)
{
    size_t i;
    for (i = 0; i + 4 <= len; i++)
        if (b[i] == 0xff && b[i + 1] == 0xff && b[i + 2] == 0xfd && b[i + 3] == 0)
            return i;
    /* keep a tail that may be a header's start */
    while (i < len && !(b[i] == 0xff))
        i++;
    return i;
}

int wr_dxl_parse_status(const uint8_t *buf, size_t len, wr_dxl_status *st, size_t *used)
{
    size_t h = find_header(buf, len), plen, end, k, n = 0;
    const uint8_t *p = buf + h;
    uint16_t crc;
    *used = h;
    if (h + 7 > len)
        return 0;
    plen = (size_t)p[5] | (size_t)p[6] << 8;
    if (plen < 4 || plen + 7 > WR_DXL_MAX_PACKET) { /* cannot be a status packet: skip its header */
        *used = h + 4;
        return -1;
    }
    end = h + 7 + plen;
    if (end > len)
        return 0;
    crc = (uint16_t)(p[7 + plen - 2] | p[7 + plen - 1] << 8);
    *used = end;
    if (crc != wr_dxl_crc(0, p, 7 + plen - 2) || p[7] != WR_DXL_STATUS) {
        *used = h + 4; /* a bad packet: its bytes may hold the next header */
        return -1;
    }
    st->id = p[4];
    st->error = p[8];
    for (k = 9; k < 7 + plen - 2; k++) { /* unstuff: FF FF FD FD -> FF FF FD */
        if (p[k] == 0xfd && p[k - 1] == 0xfd && p[k - 2] == 0xff && p[k - 3] == 0xff)
            continue;
        st->data[n++] = p[k];
    }
    st->n = (uint16_t)n;
    return 1;
}

int32_t wr_dxl_i32(const uint8_t *p)
{
    return (int32_t)((uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24);
}
