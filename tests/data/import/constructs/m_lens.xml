<!-- Mitsuba 3: a thinlens sensor (fov_axis y) on a 16 × 12 hdrfilm with a Gaussian rfilter
     and no <sampler> (Mitsuba's default: independent, 4 samples); the direct integrator;
     conductor (preset), roughconductor, dielectric (named int_ior), roughdielectric,
     thindielectric, plastic, roughplastic, blendbsdf; spot (noted: Mitsuba's falloff is
     linear in angle), directional and constant emitters. m_lens.toml is what it means. -->
<scene version="3.0.0">
    <integrator type="direct">
        <integer name="emitter_samples" value="2"/>
        <integer name="bsdf_samples" value="1"/>
    </integrator>
    <sensor type="thinlens">
        <float name="fov" value="40"/>
        <string name="fov_axis" value="y"/>
        <float name="aperture_radius" value="0.05"/>
        <float name="focus_distance" value="5"/>
        <transform name="to_world">
            <lookat origin="0, 0.5, 5" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="16"/>
            <integer name="height" value="12"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>
    <shape type="rectangle">
        <transform name="to_world"><scale value="4"/><rotate x="1" angle="-90"/><translate y="-0.4"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.5, 0.4"/></bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-2.4" y="0" z="0"/><float name="radius" value="0.35"/>
        <bsdf type="conductor"><string name="material" value="Au"/></bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-1.6" y="0" z="0"/><float name="radius" value="0.35"/>
        <bsdf type="roughconductor">
            <string name="material" value="Cu"/>
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.2"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-0.8" y="0" z="0"/><float name="radius" value="0.35"/>
        <bsdf type="dielectric">
            <string name="int_ior" value="bk7"/>
            <float name="ext_ior" value="1"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0" y="0" z="0"/><float name="radius" value="0.35"/>
        <bsdf type="roughdielectric">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.15"/>
            <float name="int_ior" value="1.5"/>
            <float name="ext_ior" value="1"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.8" y="0" z="0"/><float name="radius" value="0.35"/>
        <bsdf type="thindielectric">
            <float name="int_ior" value="1.5"/>
            <float name="ext_ior" value="1"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="1.6" y="0" z="0"/><float name="radius" value="0.35"/>
        <bsdf type="plastic">
            <rgb name="diffuse_reflectance" value="0.1, 0.3, 0.7"/>
            <float name="int_ior" value="1.5"/>
            <float name="ext_ior" value="1"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="2.4" y="0" z="0"/><float name="radius" value="0.35"/>
        <bsdf type="roughplastic">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.1"/>
            <rgb name="diffuse_reflectance" value="0.7, 0.3, 0.1"/>
            <float name="int_ior" value="1.6"/>
            <float name="ext_ior" value="1"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0" y="0.8" z="-0.8"/><float name="radius" value="0.35"/>
        <bsdf type="blendbsdf">
            <float name="weight" value="0.3"/>
            <bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.1, 0.1"/></bsdf>
            <bsdf type="conductor"><string name="material" value="Al"/></bsdf>
        </bsdf>
    </shape>
    <emitter type="spot">
        <transform name="to_world"><lookat origin="0.5, 3, 0.5" target="0.5, 0, 0.5" up="0, 0, -1"/></transform>
        <rgb name="intensity" value="6"/>
        <float name="cutoff_angle" value="40"/>
        <float name="beam_width" value="30"/>
    </emitter>
    <emitter type="directional">
        <vector name="direction" x="0.3" y="-1" z="-0.5"/>
        <rgb name="irradiance" value="1.5, 1.4, 1.2"/>
    </emitter>
    <emitter type="constant">
        <rgb name="radiance" value="0.2"/>
    </emitter>
</scene>
